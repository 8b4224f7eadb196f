"""``flightmix check`` rules of issue 20, item 7: the secondary mixer compared with the airframe
(``secondary-airframe``), and FAILSAFE_THR far below the hover throttle
(``failsafe-throttle-low``), on real broken set-ups and on good ones."""

from __future__ import annotations

from dataclasses import replace

import pytest
from check_helpers import ROOT

from flightmix.check import Finding, Severity, check_params
from flightmix.design import design_mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._airframe import Airframe
from flightmix.model._constants import GRAVITY
from flightmix.params._paramset import ParamSet

EXAMPLES = ROOT / "examples" / "airframes"
QUAD = load_airframe(EXAMPLES / "quad_x.yaml")
PLUS = load_airframe(EXAMPLES / "quad_plus.yaml")


def _problems(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity != Severity.INFO]


def _with_secondary(primary: ParamSet, secondary: ParamSet) -> ParamSet:
    """``primary`` with ``secondary``'s custom matrix as SEC_MIXER_a_b (SECONDARY_MIXER = 11),
    as ``flightmix design --secondary --merge`` writes it."""
    values: dict[str, object] = {"SECONDARY_MIXER": 11}
    for a in range(10):
        for b in range(10):
            values[f"SEC_MIXER_{a}_{b}"] = secondary[f"PRI_MIXER_{a}_{b}"]
    return primary.updated(values)


@pytest.fixture(scope="module")
def quad() -> ParamSet:
    return design_mixer(QUAD).params


# -- secondary-airframe --------------------------------------------------------------------------
def test_a_secondary_designed_for_another_airframe_is_an_error(quad: ParamSet) -> None:
    board = _with_secondary(quad, design_mixer(PLUS).params)
    assert _problems(check_params(quad, airframe=QUAD)) == []  # the primary is right
    found = _problems(check_params(board, airframe=QUAD))
    assert [f.rule for f in found] == ["secondary-airframe"]
    (f,) = found
    assert f.severity == Severity.ERROR
    assert "SECONDARY_MIXER = 11 (custom)" in f.message and "offboard" in f.message
    assert "does not match the airframe quad-x" in f.message
    assert f.params[0] == "SECONDARY_MIXER"
    assert all(p.startswith("SEC_MIXER_") for p in f.params[1:])
    assert "wiring is right" in (f.fix or "") and "--secondary" in (f.fix or "")


def test_a_secondary_with_two_motors_swapped_names_them(quad: ParamSet) -> None:
    swapped = quad.updated(
        {f"PRI_MIXER_{a}_{b}": quad[f"PRI_MIXER_{a}_{1 - b}"] for a in range(10) for b in (0, 1)}
    )
    found = _problems(check_params(_with_secondary(quad, swapped), airframe=QUAD))
    assert [f.rule for f in found] == ["secondary-airframe"]
    assert "outputs 0 and 1 are swapped" in found[0].message
    assert "swap the signal plugs" not in (found[0].fix or "")  # that would break the primary


def test_a_canned_secondary_of_another_layout_is_an_error() -> None:
    normalised = design_mixer(QUAD, normalised=True).params
    found = _problems(check_params(normalised.updated({"SECONDARY_MIXER": 1}), airframe=QUAD))
    assert [f.rule for f in found] == ["secondary-airframe"]
    assert "SECONDARY_MIXER = 1 (quad_plus)" in found[0].message


@pytest.mark.parametrize(
    "secondary", [None, 2, 255], ids=["designed-from-the-airframe", "canned-quad_x", "none"]
)
def test_a_secondary_that_matches_the_airframe_is_quiet(secondary: int | None) -> None:
    normalised = design_mixer(QUAD, normalised=True).params
    if secondary is None:
        board = _with_secondary(normalised, normalised)
    else:
        board = normalised.updated({"SECONDARY_MIXER": secondary})
    assert _problems(check_params(board, airframe=QUAD)) == []


def test_a_wrong_primary_is_not_reported_twice_for_its_copy(quad: ParamSet) -> None:
    plus = design_mixer(PLUS).params
    rules = [f.rule for f in _problems(check_params(_with_secondary(plus, plus), airframe=QUAD))]
    assert rules and "secondary-airframe" not in rules


# -- failsafe-throttle-low -----------------------------------------------------------------------
def _hovering_at(stick: float) -> tuple[ParamSet, Airframe]:
    """The quad-x example made heavy enough to hover at RC throttle ``stick`` (physical mixer:
    the hover command m g is stick x RC_MAX_THR 0.7 x NUM_MOTORS x T_max 84.68 N)."""
    airframe = replace(QUAD, mass_kg=stick * 0.7 * 84.684 / GRAVITY)
    return design_mixer(airframe).params, airframe


def test_failsafe_far_below_hover_is_found() -> None:
    params, airframe = _hovering_at(0.4)
    found = [f for f in check_params(params.updated({"FAILSAFE_THR": 0.05}), airframe=airframe)
             if f.rule == "failsafe-throttle-low"]
    assert [f.rule for f in found] == ["failsafe-throttle-low"]
    (f,) = found
    assert f.severity == Severity.WARNING
    assert "FAILSAFE_THR = 0.05 is far below the hover throttle 0.40" in f.message
    assert "lifts 13 % of its" in f.message  # 0.05 / 0.4 of the weight: the mixer is in N
    assert "e.g. 0.36" in (f.fix or "")
    assert f.params == ("FAILSAFE_THR", "RC_MAX_THR")


@pytest.mark.parametrize("failsafe", [0.3, 0.36, 0.5])
def test_failsafe_near_or_above_half_hover_is_quiet(failsafe: float) -> None:
    params, airframe = _hovering_at(0.4)
    found = check_params(params.updated({"FAILSAFE_THR": failsafe}), airframe=airframe)
    assert "failsafe-throttle-low" not in [f.rule for f in found]


def test_failsafe_low_on_a_normalised_mixer_counts_the_thrust_curve() -> None:
    heavy = replace(QUAD, mass_kg=4.0)
    params = design_mixer(heavy, normalised=True).params.updated({"FAILSAFE_THR": 0.1})
    found = [f for f in check_params(params, airframe=heavy) if f.rule == "failsafe-throttle-low"]
    assert len(found) == 1
    assert "x RC_MAX_THR 0.7 = throttle 0.07" in found[0].message


def test_failsafe_low_needs_a_mass() -> None:
    params, _ = _hovering_at(0.4)
    found = check_params(params.updated({"FAILSAFE_THR": 0.05}))
    assert "failsafe-throttle-low" not in [f.rule for f in found]
