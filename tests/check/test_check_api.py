"""The check API: exports, the rule catalogue and its page in docs/, boards, hover, airframes."""

from __future__ import annotations

import doctest
import importlib
import re
from pathlib import Path

import numpy as np
import pytest
from check_helpers import AIRFRAMES, GOOD, ROOT

import flightmix
from flightmix.check import RULES, Finding, Severity, check_params
from flightmix.check._airframes import direction_name, expected_airframe, from_canned
from flightmix.check._context import NOMINAL_HOVER_THROTTLE, build_context, max_thrust
from flightmix.design import design_mixer
from flightmix.firmware._boards import BOARDS, BoardError, board, rate_kind
from flightmix.formats._flightmix_file import load_airframe
from flightmix.params import load_params
from flightmix.params._paramset import ParamSet

DOCTEST_MODULES = [
    "flightmix.firmware._boards",
    "flightmix.check._findings",
    "flightmix.check._scan",
    "flightmix.check._api",
    "flightmix.check._airframes",
    "flightmix.check._render",
]


@pytest.mark.parametrize("name", DOCTEST_MODULES)
def test_doctests(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name))
    assert result.attempted > 0 and result.failed == 0


def test_exported_from_flightmix() -> None:
    assert flightmix.check_params is check_params
    assert flightmix.Finding is Finding
    assert {"check_params", "check_file", "Finding"} <= set(flightmix.__all__)


def test_rule_catalogue() -> None:
    assert len(RULES) >= 50
    for rule_id, rule in RULES.items():
        assert rule.id == rule_id
        assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)+", rule_id), rule_id
        assert isinstance(rule.severity, Severity)
        assert rule.summary and "\n" not in rule.summary


def test_docs_list_every_rule_with_its_severity() -> None:
    page = (ROOT / "docs" / "check.md").read_text(encoding="utf-8")
    rows = dict(re.findall(r"^\| `([a-z0-9-]+)` \| (error|warning|info) \|", page, re.M))
    assert rows == {rule_id: rule.severity.value for rule_id, rule in RULES.items()}


def test_finding_json_is_stable() -> None:
    f = Finding("primary-invalid", Severity.ERROR, "m", ("PRIMARY_MIXER",), "fix it", 3)
    assert f.to_json() == {
        "rule": "primary-invalid",
        "severity": "error",
        "message": "m",
        "fix": "fix it",
        "params": ["PRIMARY_MIXER"],
        "line": 3,
    }
    assert f.text() == "m; fix it"


def test_check_params_takes_a_plain_mapping_and_reports_what_it_cannot_hold() -> None:
    findings = check_params(
        {"PRIMARY_MIXER": 2, "FAILSAFE_THR": 0.3, "PRIMARY_MIXR": 1, "RC_F_AXIS": 1.5}
    )
    rules = {f.rule: f for f in findings}
    assert set(rules) == {
        "param-unknown",
        "param-bad-value",
        "motor-param-unset",
        "secondary-invalid",
    }
    assert "PRIMARY_MIXER" in rules["param-unknown"].message


def test_check_params_reports_unknown_names_kept_by_the_strict_loader(tmp_path: Path) -> None:
    path = tmp_path / "p.yaml"
    text = GOOD["quad_x"][0].read_text() + "- {name: MOTOR_MIN_PWM, type: 6, value: 1000}\n"
    path.write_text(text)
    params = load_params(path)  # keeps names the board does not have
    (legacy,) = [f for f in check_params(params) if f.rule == "param-legacy-name"]
    assert legacy.line == len(text.splitlines())


def test_findings_are_sorted_errors_first() -> None:
    findings = check_params(
        {"PRIMARY_MIXER": 2, "FAILSAFE_THR": -1, "PRI_MIXER_3_0": 0.5, "USE_MOTOR_PARAM": 0}
    )
    ranks = [f.severity.rank for f in findings]
    assert ranks == sorted(ranks)
    assert [f.severity for f in findings] == [Severity.ERROR, Severity.WARNING, Severity.INFO]


def test_boards() -> None:
    assert list(BOARDS) == ["varmint", "pixracer-pro"]
    v, p = board("varmint"), board("Pixracer_Pro")
    assert (v.n_outputs, p.n_outputs) == (10, 8)
    assert v.timer_groups == ((0, 1, 2, 3), (4, 5, 6, 7), (8, 9))
    assert p.timer_groups == ((0, 1, 2, 3), (4, 5), (6, 7))
    rates = [490.0, 490.0, 490.0, 50.0, 490.0, 50.0, 50.0, 490.0, 600000.0, 50.0]
    assert v.effective_rates(rates) == (50.0,) * 4 + (490.0,) * 4 + (50.0, 50.0)
    assert p.effective_rates(rates) == (50.0,) * 4 + (50.0, 50.0, 490.0, 490.0)
    assert [rate_kind(r) for r in (0.0, 490.0, 491.0, 150000.0, 1200000.0, 1200001.0, -1.0)] == [
        "pwm", "pwm", "invalid", "dshot", "dshot", "invalid", "invalid",
    ]  # fmt: skip
    with pytest.raises(BoardError, match="varmint, pixracer-pro"):
        board("naze32")
    with pytest.raises(BoardError):
        check_params({"PRIMARY_MIXER": 2}, board="naze32")


def test_max_thrust_is_the_reference_figure() -> None:
    assert max_thrust(ParamSet.empty()) == pytest.approx(292.28, abs=0.01)


def test_hover_without_a_mass_is_half_throttle() -> None:
    params, _ = GOOD["quad_x"]
    ctx = build_context(load_params(params), board("varmint"), None)
    assert ctx.hover is not None and ctx.hover.basis == "nominal"
    assert ctx.hover.u[2] == -NOMINAL_HOVER_THROTTLE
    assert np.allclose(ctx.hover.outputs[:4], 0.5)


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_hover_with_a_mass_matches_the_design_report(normalised: bool) -> None:
    """Two independent routes to the hover throttle: the design module's report, and check's
    (the firmware mixer on -m g for a physical mixer; a throttle sweep through the airframe's
    motor model for a normalised one)."""
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    design = design_mixer(af, normalised=normalised)
    assert design.report.hover is not None
    ctx = build_context(design.params, board("varmint"), expected_airframe(af))
    assert ctx.hover is not None and ctx.hover.basis == "mass" and ctx.hover.reachable
    assert np.allclose(ctx.hover.outputs[:4], design.report.hover.raw[:4], atol=2e-3)


def test_canned_layouts_as_airframes() -> None:
    quad = from_canned(2)
    assert [a.label for a in quad.actuators] == [
        "rotor 1 (front-right, CCW)",
        "rotor 2 (back-right, CW)",
        "rotor 3 (back-left, CCW)",
        "rotor 4 (front-left, CW)",
    ]
    y6 = expected_airframe("y6")
    assert y6.actuators[0].label == "rotor 1 (front-right, upper, CCW)"
    assert [a.kind for a in expected_airframe("vtail").actuators] == ["servo"] * 3 + ["motor"]
    assert direction_name(180) == "back" and direction_name(337.6) == "front"


def test_an_airframe_object_can_be_given() -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    params = load_params(GOOD["quad_normalised"][0])
    assert [f.rule for f in check_params(params, airframe=af)] == []
    swapped = params.updated(
        {"PRI_MIXER_OUT_0": 0, "PRI_MIXER_OUT_1": 0}  # two rotors no longer driven
    )
    rules = [f.rule for f in check_params(swapped, airframe=af)]
    assert rules.count("airframe-output") == 2
