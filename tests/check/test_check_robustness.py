"""Whatever a parameter file holds, ``check`` reports findings and never fails."""

from __future__ import annotations

from pathlib import Path

import pytest
from check_helpers import AIRFRAMES, GOOD
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from flightmix.check import RULES, check_params
from flightmix.cli import main
from flightmix.params import load_params
from flightmix.params._paramset import ParamSet

BASES = [load_params(GOOD[name][0]) for name in ("quad_normalised", "quad_physical", "vtail")]

_INTS = {
    "PRIMARY_MIXER": st.integers(-3, 300),
    "SECONDARY_MIXER": st.integers(-3, 300),
    "USE_MOTOR_PARAM": st.integers(0, 2),
    "FIXED_WING": st.integers(0, 1),
    "RC_F_AXIS": st.integers(-2, 5),
    "ARM_SPIN_MOTORS": st.integers(0, 1),
    "NUM_MOTORS": st.integers(0, 12),
    **{f"PRI_MIXER_OUT_{i}": st.integers(-1, 5) for i in range(10)},
}
_NUMBER = st.one_of(
    st.sampled_from([0.0, -1.0, 1.0, 50.0, 490.0, 1e6, -1e-9, 3e38]),
    st.floats(-1e6, 1e6, allow_nan=False, width=32),
)
_FLOATS = [
    "MOTOR_IDLE_THR", "FAILSAFE_THR", "MOTOR_KV", "MOTOR_RESISTANCE", "PROP_DIAMETER",
    "PROP_CT", "PROP_CQ", "NO_LOAD_CURRENT", "BATT_VOLT_MAX",
    *(f"PRI_MIXER_PWM_{i}" for i in range(10)),
    *(f"PRI_MIXER_{a}_{b}" for a in range(10) for b in range(10)),
    *(f"SEC_MIXER_{a}_{b}" for a in (2, 3, 4, 5) for b in range(4)),
]  # fmt: skip


@st.composite
def _changes(draw: st.DrawFn) -> dict[str, object]:
    out: dict[str, object] = {}
    for name in draw(st.lists(st.sampled_from(sorted(_INTS)), max_size=4)):
        out[name] = draw(_INTS[name])
    for name in draw(st.lists(st.sampled_from(_FLOATS), max_size=6)):
        out[name] = draw(_NUMBER)
    return out


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    base=st.sampled_from(BASES),
    changes=_changes(),
    airframe=st.sampled_from([None, "quad_x", "hex_x", "vtail", str(AIRFRAMES / "quad_x.yaml")]),
)
# Found by random runs: a valid physical file whose maximum thrust overflows float32.
@example(base=BASES[1], changes={"BATT_VOLT_MAX": 3e38}, airframe=None)
def test_any_parameter_set_gives_findings_not_exceptions(
    base: ParamSet, changes: dict[str, object], airframe: str | None
) -> None:
    findings = check_params(base.updated(changes), airframe=airframe)
    for f in findings:
        assert f.rule in RULES
        assert f.severity == RULES[f.rule].severity
        assert f.message and "\n" not in f.text()


def test_an_airframe_file_that_cannot_be_read_is_bad_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    broken = tmp_path / "broken_airframe.yaml"
    broken.write_text((AIRFRAMES / "quad_x.yaml").read_text().replace("spin: CCW", "spin: UP", 1))
    code = main(["check", str(GOOD["quad_x"][0]), "--airframe", str(broken)])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.splitlines()) == 1 and "broken_airframe.yaml" in err


def test_a_thrust_beyond_float32_is_a_finding() -> None:
    findings = check_params(BASES[1].updated({"BATT_VOLT_MAX": 3e38}))
    overflow = [f for f in findings if f.rule == "motor-constants" and "float32" in f.message]
    assert len(overflow) == 1 and "BATT_VOLT_MAX" in overflow[0].params
