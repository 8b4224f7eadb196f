"""The one rotor model entry point (issue 23): parameters <-> :class:`RotorModel`, the one speed
solver, and every physical constant written once, in :mod:`flightmix.model._constants`."""

from __future__ import annotations

import io
import math
import re
import tokenize
from pathlib import Path

import numpy as np
import pytest

from flightmix.check._context import max_thrust as check_max_thrust
from flightmix.design import design_mixer
from flightmix.firmware import _kernel as k
from flightmix.firmware._controller import max_thrust as firmware_max_thrust
from flightmix.firmware._f32 import round_f32
from flightmix.firmware._mixer import Mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._constants import DEFAULT_AIR_DENSITY
from flightmix.model._motor import ROTOR_PARAMS, MotorModel, RotorModel, steady_speed
from flightmix.params import load_params
from flightmix.params._paramset import ParamSet

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "flightmix"
PARAM_FILES = sorted((ROOT / "examples" / "params").glob("*.yaml"))
DESIGNED = ("quad_x", "hex_tilted", "y6")

#: What the code before issue 23 computed (each site's own mapping and root), as float hex:
#: MOTOR_RESISTANCE, MOTOR_KV, NO_LOAD_CURRENT, PROP_DIAMETER, PROP_CT, PROP_CQ, Omega_max at
#: BATT_VOLT_MAX and 1.225 kg/m^3, firmware constants (C1, R i0, K_V), the check's T_max
#: (NUM_MOTORS x), the firmware controller's max_thrust, the mixer kernel's float32 C1, R i0, K_V.
OLD: dict[str, tuple[str, ...]] = {
    "quad_x-swapped.yaml": (
        "0x1.5810620000000p-5",
        "0x1.1782d40000000p-6",
        "0x1.8000000000000p+0",
        "0x1.8624de0000000p-2",
        "0x1.3333340000000p-4",
        "0x1.26e9780000000p-8",
        "0x1.312b2c6119bccp+10",
        "0x1.2e6221738ccfdp-19",
        "0x1.020c498000000p-4",
        "0x1.1782d40000000p-6",
        "0x1.2447628bb14c5p+8",
        "0x1.2447620000000p+8",
        "0x1.2e62220000000p-19",
        "0x1.020c4a0000000p-4",
        "0x1.1782d40000000p-6",
    ),
    "quad_x.yaml": (
        "0x1.5810620000000p-5",
        "0x1.1782d40000000p-6",
        "0x1.8000000000000p+0",
        "0x1.8624de0000000p-2",
        "0x1.3333340000000p-4",
        "0x1.26e9780000000p-8",
        "0x1.312b2c6119bccp+10",
        "0x1.2e6221738ccfdp-19",
        "0x1.020c498000000p-4",
        "0x1.1782d40000000p-6",
        "0x1.2447628bb14c5p+8",
        "0x1.2447620000000p+8",
        "0x1.2e62220000000p-19",
        "0x1.020c4a0000000p-4",
        "0x1.1782d40000000p-6",
    ),
    "vtail-board.yaml": (
        "0x1.5810620000000p-5",
        "0x1.1782d40000000p-6",
        "0x1.8000000000000p+0",
        "0x1.8624de0000000p-2",
        "0x1.3333340000000p-4",
        "0x1.26e9780000000p-8",
        "0x1.312b2c6119bccp+10",
        "0x1.2e6221738ccfdp-19",
        "0x1.020c498000000p-4",
        "0x1.1782d40000000p-6",
        "0x1.2447628bb14c5p+8",
        "0x1.2447620000000p+8",
        "0x1.2e62220000000p-19",
        "0x1.020c4a0000000p-4",
        "0x1.1782d40000000p-6",
    ),
    "quad_x": (
        "0x1.eb851e0000000p-4",
        "0x1.541efc0000000p-7",
        "0x1.0000000000000p-1",
        "0x1.0418940000000p-2",
        "0x1.c28f5c0000000p-4",
        "0x1.d7dbf40000000p-8",
        "0x1.312e9f69db975p+10",
        "0x1.2b30f971c3e7cp-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
        "0x1.52bc903bf4336p+6",
        "0x1.52bc920000000p+6",
        "0x1.2b30fa0000000p-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
    ),
    "hex_tilted": (
        "0x1.eb851e0000000p-4",
        "0x1.541efc0000000p-7",
        "0x1.0000000000000p-1",
        "0x1.0418940000000p-2",
        "0x1.c28f5c0000000p-4",
        "0x1.d7dbf40000000p-8",
        "0x1.312e9f69db975p+10",
        "0x1.2b30f971c3e7cp-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
        "0x1.fc1ad859ee4d1p+6",
        "0x1.fc1ada0000000p+6",
        "0x1.2b30fa0000000p-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
    ),
    "y6": (
        "0x1.eb851e0000000p-4",
        "0x1.541efc0000000p-7",
        "0x1.0000000000000p-1",
        "0x1.0418940000000p-2",
        "0x1.c28f5c0000000p-4",
        "0x1.d7dbf40000000p-8",
        "0x1.312e9f69db975p+10",
        "0x1.2b30f971c3e7cp-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
        "0x1.fc1ad859ee4d1p+6",
        "0x1.fc1ada0000000p+6",
        "0x1.2b30fa0000000p-19",
        "0x1.eb851e0000000p-5",
        "0x1.541efc0000000p-7",
    ),
}


def _params(case: str) -> ParamSet:
    if case.endswith(".yaml"):
        return load_params(str(ROOT / "examples" / "params" / case))
    return design_mixer(load_airframe(ROOT / "examples" / "airframes" / f"{case}.yaml")).params


def test_the_old_figures_cover_every_example_parameter_file() -> None:
    assert sorted(OLD) == sorted([p.name for p in PARAM_FILES] + list(DESIGNED))


@pytest.mark.parametrize("case", sorted(OLD))
def test_from_params_gives_what_the_old_code_computed(case: str) -> None:
    params = _params(case)
    want = [float.fromhex(x) for x in OLD[case]]
    rotor = RotorModel.from_params(params)
    assert rotor.rho == DEFAULT_AIR_DENSITY
    fields = (rotor.resistance_ohm, rotor.kv_v_s_per_rad, rotor.no_load_current_a)
    fields += (rotor.diameter_m, rotor.ct, rotor.cq)
    assert list(fields) == want[:6]
    assert rotor.omega(params.float_value("BATT_VOLT_MAX")) == want[6]
    assert list(rotor.firmware_constants()) == want[7:10]
    assert check_max_thrust(params) == want[10]
    names = (*ROTOR_PARAMS, "BATT_VOLT_MAX", "NUM_MOTORS")
    values = {n: params.value(n) for n in names}
    assert firmware_max_thrust(values, round_f32(DEFAULT_AIR_DENSITY)) == want[11]
    mixer = Mixer(params)
    kernel = [float(mixer._fcfg[i]) for i in (k.F_MOTOR_C1, k.F_MOTOR_K0, k.F_MOTOR_KV)]
    assert kernel == want[12:15]


@pytest.mark.parametrize("case", sorted(OLD))
def test_to_params_round_trips(case: str) -> None:
    params = _params(case)
    rotor = RotorModel.from_params(params)
    written = rotor.to_params()
    assert list(written) == list(ROTOR_PARAMS)
    assert written == {n: params.float_value(n) for n in ROTOR_PARAMS}
    assert RotorModel.from_params(written) == rotor  # a plain mapping reads the same
    assert RotorModel.from_params(params.updated(written)) == rotor
    prop, motor = rotor.parts()
    assert RotorModel.of(prop, motor, rotor.rho) == rotor


def test_a_parameter_set_falls_back_to_the_firmware_defaults() -> None:
    empty = ParamSet.empty()
    rotor = RotorModel.from_params(empty, 1.0)
    assert rotor.to_params() == {n: empty.float_value(n) for n in ROTOR_PARAMS}
    assert rotor.rho == 1.0


def test_one_solver_for_floats_and_arrays() -> None:
    rotor = RotorModel(0.12, 0.0104, 0.5, 0.254, 0.11, 0.0072)
    volts = np.array([3.0, 8.4, 16.8])
    bank = MotorModel.of([rotor] * 3, 16.8)
    squared = bank.omega_squared((volts / 16.8)[None, :])[0]
    assert squared.tolist() == [rotor.omega(float(v)) ** 2 for v in volts]
    a, b, c = rotor.coefficients()
    assert steady_speed(a, b, 16.8 - c) == rotor.omega(16.8)
    assert isinstance(steady_speed(a, b, 16.8 - c), float)
    with pytest.raises(ValueError):  # no real speed: Python's float semantics kept
        steady_speed(-1.0, 0.0, 1.0)


# -- every physical constant once ---------------------------------------------------------------
#: Values that are physical constants or firmware limits: written only in model/_constants.py.
CONSTANTS = (1.225, 9.80665, 9.81, 0.0254)
#: The motor-model limit MIN_MOTOR_KV (1e-7 is also a plain float tolerance elsewhere: it counts
#: on a line about K_V).
KV_LIMIT = 1e-7
_KV_LINE = re.compile(r"\bk[vq]\b|KV|KQ")


def _number_literals(path: Path) -> list[tuple[int, float, str]]:
    """(line, value, line text) of every numeric literal in ``path`` (not strings or comments:
    messages and docstrings may name the value)."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    found = []
    for tok in tokenize.generate_tokens(io.StringIO(text).readline):
        if tok.type != tokenize.NUMBER:
            continue
        try:
            value = float(tok.string.replace("_", ""))
        except ValueError:  # complex or hex int
            continue
        found.append((tok.start[0], value, lines[tok.start[0] - 1]))
    return found


def test_physical_constants_are_written_only_in_model_constants() -> None:
    home = SRC / "model" / "_constants.py"
    stray = []
    for path in sorted(SRC.rglob("*.py")):
        if path == home:
            continue
        for line, value, text in _number_literals(path):
            kv_limit = math.isclose(value, KV_LIMIT, rel_tol=0.0) and _KV_LINE.search(text)
            if value in CONSTANTS or kv_limit:
                stray.append(f"{path.relative_to(ROOT)}:{line}: {text.strip()}")
    assert not stray, "import it from flightmix.model._constants:\n" + "\n".join(stray)


def test_the_literal_test_finds_a_literal(tmp_path: Path) -> None:
    bad = tmp_path / "bad.py"
    bad.write_text('rho = 1.225  # 9.81 in a comment is fine\nok = "9.80665"\nif kv < 1e-7:\n')
    assert [(n, v) for n, v, _ in _number_literals(bad)] == [(1, 1.225), (3, 1e-7)]
