"""``flightmix check --airframe`` on designed mixers: hybrid (motor and servo) mixers in both
forms, spin findings whose fix can be followed, rotors with their own motor model, and every
example airframe designed then checked."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest
from check_helpers import ROOT

from flightmix.check import Finding, Severity, check_file, check_params
from flightmix.cli import main
from flightmix.design import design_mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._airframe import Airframe, Motor, Propeller
from flightmix.params._paramset import ParamSet

EXAMPLES = ROOT / "examples" / "airframes"
QUADPLANE = EXAMPLES / "quadplane.yaml"
QUAD = EXAMPLES / "quad_x.yaml"


def _designed(airframe: Airframe, normalised: bool) -> ParamSet:
    return design_mixer(airframe, normalised=normalised).params


def _swap_columns(params: ParamSet, b: int, c: int) -> ParamSet:
    changes: dict[str, object] = {}
    for a in range(10):
        changes[f"PRI_MIXER_{a}_{b}"] = params[f"PRI_MIXER_{a}_{c}"]
        changes[f"PRI_MIXER_{a}_{c}"] = params[f"PRI_MIXER_{a}_{b}"]
    return params.updated(changes)


def _negated(params: ParamSet, *names: str) -> ParamSet:
    return params.updated({n: -float(params[n]) for n in names})


def _problems(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity != Severity.INFO]


def _rules(findings: list[Finding]) -> list[str]:
    return [f.rule for f in _problems(findings)]


# -- hybrid mixers: servo columns count in both forms -------------------------------------------
@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_a_reversed_aileron_of_a_hybrid_mixer_is_found(normalised: bool) -> None:
    """Physical form: motor columns are Omega^2 (1e4..1e5 per N m), the aileron's a deflection
    (1e-2 per N m); the comparison must not drown the servo in the motors' scale."""
    af = load_airframe(QUADPLANE)
    params = _designed(af, normalised)
    assert _rules(check_params(params, airframe=af)) == []
    findings = check_params(_negated(params, "PRI_MIXER_3_4"), airframe=af)
    (hit,) = [f for f in findings if f.rule == "airframe-roll-sign"]
    assert "output 4 (aileron)" in hit.message and "PRI_MIXER_3_4" in hit.params
    # The fix gives the value in the board's units (a deflection per N m when physical).
    want = float(params["PRI_MIXER_3_4"])
    assert f"set PRI_MIXER_3_4 = {want:.4g}" in (hit.fix or "")


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_swapped_servos_of_a_hybrid_mixer_are_found(normalised: bool) -> None:
    af = load_airframe(QUADPLANE)
    swapped = _swap_columns(_designed(af, normalised), 4, 5)
    findings = check_params(swapped, airframe=af)
    (hit,) = [f for f in findings if f.rule == "airframe-swapped"]
    assert "outputs 4 and 5 are swapped" in hit.message


# -- spin findings ------------------------------------------------------------------------------
@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_a_corrupted_yaw_entry_of_a_custom_mixer_is_fixed_in_the_mixer(normalised: bool) -> None:
    af = load_airframe(QUAD)
    params = _designed(af, normalised)
    bad = _negated(params, "PRI_MIXER_5_0")
    (hit,) = [f for f in check_params(bad, airframe=af) if f.rule == "airframe-spin-reversed"]
    fix = hit.fix or ""
    assert fix.startswith("correct the mixer: set PRI_MIXER_5_0 = ")
    assert float(fix.split("= ")[1].split(",")[0]) == pytest.approx(
        float(params["PRI_MIXER_5_0"]), rel=1e-3
    )
    assert "wire" not in fix and "propeller" not in fix  # not a hardware change
    assert "like a CW rotor" in hit.message  # rotor 1 is CCW: the gain is a CW rotor's


def test_following_the_fix_does_not_bring_the_finding_back() -> None:
    """The reviewer's loop: the old fix said to make rotor 1 spin CW; doing so (and saying so in
    the airframe) kept the finding, now suggesting CW for a rotor that already is."""
    af = load_airframe(QUAD)
    bad = _negated(_designed(af, False), "PRI_MIXER_5_0")
    rotors = list(af.rotors)
    rotors[0] = replace(rotors[0], spin="CW")
    followed = replace(af, rotors=tuple(rotors))
    hits = [f for f in check_params(bad, airframe=followed) if f.rule == "airframe-spin-reversed"]
    for f in hits:
        assert "spin CW" not in f.text() and "a CW rotor" not in f.text(), f.text()
        assert (f.fix or "").startswith("correct the mixer")
    # Correcting the mixer as the first fix said clears it.
    fixed = check_params(_designed(af, False), airframe=af)
    assert not [f for f in fixed if f.rule == "airframe-spin-reversed"]


def test_a_canned_mixer_gets_a_rotor_fix_with_the_other_spin() -> None:
    af = load_airframe(QUAD)
    rotors = list(af.rotors)
    rotors[0] = replace(rotors[0], spin="CW")  # the vehicle's rotor 1 spins CW
    vehicle = replace(af, rotors=tuple(rotors))
    params = ParamSet.from_mapping({"PRIMARY_MIXER": 2, "FAILSAFE_THR": 0.3})
    (hit,) = [f for f in check_params(params, airframe=vehicle) if f.rule.startswith("airframe")]
    assert hit.rule == "airframe-spin-reversed" and "output 0" in hit.message
    assert "make that rotor spin CCW" in (hit.fix or "")
    assert "spin CW" not in (hit.fix or "")


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_a_mixer_designed_with_one_spin_wrong_names_that_rotor(normalised: bool) -> None:
    af = load_airframe(QUAD)
    rotors = list(af.rotors)
    rotors[0] = replace(rotors[0], spin="CW")
    params = _designed(replace(af, rotors=tuple(rotors)), normalised)
    findings = check_params(params, airframe=QUAD)
    airframe_rules = [f for f in findings if f.rule.startswith("airframe")]
    assert [f.rule for f in airframe_rules] == ["airframe-spin-reversed"]
    (hit,) = airframe_rules
    assert "rotor 1 (front-right, CCW) on output 0 spinning CW" in hit.message
    assert "redesign the mixer" in (hit.fix or "") and "rotors[0].spin" in (hit.fix or "")


# -- rotors with their own motor or propeller ---------------------------------------------------
def _own_pusher() -> Airframe:
    af = load_airframe(QUADPLANE)
    rotors = list(af.rotors)
    rotors[4] = replace(
        rotors[4],
        propeller=Propeller(11 * 0.0254, 0.09, 0.005),
        motor=Motor.from_rpm_per_volt(0.08, 600, 0.8),
    )
    return replace(af, rotors=tuple(rotors))


def test_a_rotor_with_its_own_motor_under_the_shared_motor_model_is_a_warning() -> None:
    af = _own_pusher()
    physical = check_params(_designed(af, False), airframe=af)
    (hit,) = [f for f in physical if f.rule == "motor-params-airframe"]
    assert hit.severity == Severity.WARNING
    assert "pusher" in hit.message and "output 8" in hit.message
    assert "own motor and propeller" in hit.message and "--normalised" in (hit.fix or "")
    # The normalised form accounts for each rotor's motor in the mixer: nothing to say.
    assert not [f for f in check_params(_designed(af, True), airframe=af)
                if f.rule == "motor-params-airframe"]  # fmt: skip


def test_the_quadplane_example_shares_its_motor_model() -> None:
    af = load_airframe(QUADPLANE)
    assert all(r.motor is None and r.propeller is None for r in af.rotors)
    assert not [w for w in design_mixer(af).warnings if "own motor" in w]


# -- timer groups -------------------------------------------------------------------------------
def test_a_harmful_group_rate_is_one_error_not_a_warning_as_well() -> None:
    params = _designed(load_airframe(QUAD), True).updated({"PRI_MIXER_PWM_3": 50})
    rules = _rules(check_params(params))
    assert rules == ["pwm-group-harmful"]


# -- every example, designed then checked -------------------------------------------------------
#: What remains after ``flightmix design`` then ``flightmix check --airframe`` of the same
#: airframe: nothing (the design writes FAILSAFE_THR = 0.3 since issue 13).
EXPECTED_WARNINGS: set[str] = set()


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.stem)
def test_every_example_designed_then_checked_is_clean(
    path: Path, normalised: bool, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "board.yaml"
    argv = ["design", str(path), "-o", str(out), *(["--normalised"] if normalised else [])]
    assert main(argv) == 0
    capsys.readouterr()
    report = check_file(out, board="varmint", airframe=str(path))
    assert not report.errors, [f.text() for f in report.errors]
    left = {f.rule for f in report.findings if f.severity == Severity.WARNING}
    assert left <= EXPECTED_WARNINGS, [f.text() for f in report.findings]
    assert left == EXPECTED_WARNINGS
