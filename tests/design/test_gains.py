"""Designed controller gains (flightmix.design._gains): the poles they place, the limits they
respect, the file ``design`` writes, and flights of every example multirotor on its own file.

The closed-loop polynomials are written out here from the firmware's PID form
(controller_kernel: angle ``P e + I int e - D p``, rate ``P e + I int e``) and the rigid body
with a first-order motor lag, not taken from flightmix.design._gains.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightmix.design._design import design_mixer
from flightmix.design._gains import (
    DAMPING,
    DEFAULT_MOTOR_TIME_CONSTANT_S,
    INTEGRAL_RATIO,
    LOOP_DELAY_S,
    MAX_LOOP_GAIN_BOOST,
    MIN_GAIN_MARGIN_DB,
    MIN_PHASE_MARGIN_DEG,
    REFERENCE_YAW_RATE_RAD_S,
    design_gains,
    loop_gain_boost,
    loop_margins,
    parse_bandwidth,
    report_lines,
)
from flightmix.errors import DesignError
from flightmix.formats._flightmix_file import load_airframe
from flightmix.params import load_params
from flightmix.sim._loop import simulate
from flightmix.sim._montecarlo import monte_carlo
from flightmix.sim._scenario import builtin_scenario
from flightmix.sim._vehicle import sim_vehicle

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
EXAMPLES = ("quad_x", "quad_plus", "hex_x", "hex_tilted", "octo_x", "x8", "y6", "quadplane")
QUAD = ([0.015, 0.015, 0.028], [2.29, 2.29, 0.24], 0.03)


SCENARIOS = ("hover", "roll-step", "pitch-step", "yaw-step")


def _poles(coeffs: list[float]) -> np.ndarray[Any, Any]:
    return np.sort_complex(np.roots(coeffs))


# -- the mathematics ----------------------------------------------------------------------------
def test_angle_loop_poles_are_where_stated() -> None:
    g = design_gains(*QUAD)
    lag = 0.03 + LOOP_DELAY_S
    j = 0.015
    loop = g.loop("PID_ROLL_ANG")
    # T J s^4 + J s^3 + D s^2 + P s + I, from J s^2 (T s + 1) theta = P e + I e / s - D s theta;
    # the placed gains are the written ones over the loop-gain boost
    b = loop.boost
    assert b > 1.0
    poles = _poles([lag * j, j, loop.d / b, loop.p / b, loop.i / b])
    w = 2 * math.pi * loop.bandwidth_hz
    pair = [p for p in poles if p.imag > 1e-6]
    assert len(pair) == 1
    assert abs(pair[0]) == pytest.approx(w, rel=1e-6)
    assert -pair[0].real / abs(pair[0]) == pytest.approx(DAMPING, rel=1e-6)
    real = sorted(-p.real for p in poles if abs(p.imag) < 1e-6)
    assert real[0] == pytest.approx(INTEGRAL_RATIO * w, rel=1e-6)
    assert real[1] == pytest.approx(2 * math.pi * loop.fast_pole_hz, rel=1e-6)
    assert real[1] >= 2.0 * w * (1 - 1e-9)  # the default rule: the pair dominates
    assert all(p.real < 0 for p in poles)


def test_rate_loop_poles_are_where_stated() -> None:
    g = design_gains(*QUAD)
    lag = 0.03 + LOOP_DELAY_S
    for name, j in (("PID_YAW_RATE", 0.028), ("PID_ROLL_RATE", 0.015)):
        loop = g.loop(name)
        assert loop.d == 0.0
        poles = _poles([lag * j, j, loop.p, loop.i])
        pair = [p for p in poles if p.imag > 1e-6]
        assert abs(pair[0]) == pytest.approx(2 * math.pi * loop.bandwidth_hz, rel=1e-6)
        assert -pair[0].real / abs(pair[0]) == pytest.approx(DAMPING, rel=1e-6)


def test_margins_are_stated_and_sane() -> None:
    g = design_gains(*QUAD)
    for loop in g.loops:
        assert MIN_PHASE_MARGIN_DEG <= loop.phase_margin_deg < 60.0
        assert loop.gain_margin_db >= MIN_GAIN_MARGIN_DB
        b = loop.boost
        assert 0.5 * loop.bandwidth_hz < loop.crossover_hz < 3.0 * b * loop.bandwidth_hz


def test_the_boost_is_the_largest_within_the_margins_and_the_authority() -> None:
    lag, j = 0.03, 0.015
    g = design_gains(*QUAD)
    roll = g.loop("PID_ROLL_ANG")
    p, i, d = roll.p / roll.boost, roll.i / roll.boost, roll.d / roll.boost
    assert roll.boost == loop_gain_boost(j, lag, p, i, d, math.inf)
    if roll.boost < MAX_LOOP_GAIN_BOOST:  # one step more breaks a margin
        k = roll.boost + 0.05
        _, pm, gm = loop_margins(j, lag, LOOP_DELAY_S, k * p, k * i, k * d, True)
        assert pm < MIN_PHASE_MARGIN_DEG or gm < MIN_GAIN_MARGIN_DB
    # a small authority caps it: P for the reference step stays within it
    capped = loop_gain_boost(j, lag, p, i, d, 1.5 * p)
    assert 1.0 <= capped <= 1.5 and capped * p <= 1.5 * p
    # a target asked for is placed as asked: no boost
    asked = design_gains(*QUAD, bandwidth_hz=(1.0, None))
    assert asked.loop("PID_ROLL_ANG").boost == 1.0


def test_slower_motors_give_a_lower_bandwidth_and_an_assumed_lag_is_said() -> None:
    fast = design_gains(*QUAD)
    slow = design_gains(QUAD[0], QUAD[1], 0.06)
    assert slow.bandwidth_hz[0] < fast.bandwidth_hz[0]
    assumed = design_gains(QUAD[0], QUAD[1], 0.0)
    assert assumed.motor_time_constant_s == DEFAULT_MOTOR_TIME_CONSTANT_S
    assert assumed.motor_time_constant_assumed
    assert any("assumed" in line for line in assumed.how)


def test_small_authority_lowers_the_bandwidth_to_fit() -> None:
    roomy = design_gains(*QUAD)
    tight = design_gains(QUAD[0], [2.29, 2.29, 0.05], 0.03)
    yaw = tight.loop("PID_YAW_RATE")
    assert yaw.bandwidth_hz < roomy.loop("PID_YAW_RATE").bandwidth_hz
    assert yaw.p * REFERENCE_YAW_RATE_RAD_S == pytest.approx(0.05, rel=1e-6)
    assert any("authority" in line for line in tight.how)
    # roll/pitch untouched by the yaw authority
    assert tight.bandwidth_hz[0] == roomy.bandwidth_hz[0]


def test_asked_bandwidth_is_used_and_too_high_is_refused() -> None:
    g = design_gains(*QUAD, bandwidth_hz=(1.0, 0.5))
    assert g.bandwidth_hz == pytest.approx((1.0, 0.5))
    assert g.loop("PID_ROLL_ANG").p < design_gains(*QUAD).loop("PID_ROLL_ANG").p
    with pytest.raises(DesignError, match=r"at most [0-9.]+ Hz"):
        design_gains(*QUAD, bandwidth_hz=(5.0, None))
    with pytest.raises(DesignError, match="yaw"):
        design_gains(*QUAD, bandwidth_hz=(None, 5.0))


def test_parse_bandwidth() -> None:
    assert parse_bandwidth("1.5") == (1.5, None)
    assert parse_bandwidth("1.5, 0.8") == (1.5, 0.8)
    for bad in ("fast", "1,2,3", "0", "-1", "nan"):
        with pytest.raises(DesignError, match="--bandwidth-hz"):
            parse_bandwidth(bad)


def test_bad_vehicle_figures_are_refused() -> None:
    with pytest.raises(DesignError, match="inertia"):
        design_gains([0.015, 0.0, 0.028], QUAD[1], 0.03)
    with pytest.raises(DesignError, match="authority"):
        design_gains(QUAD[0], [2.29, -1.0, 0.24], 0.03)


# -- the design ---------------------------------------------------------------------------------
def test_design_writes_the_gains_and_the_report_says_how() -> None:
    d = design_mixer(load_airframe(AIRFRAMES / "quad_x.yaml"))
    assert d.gains is not None
    for name, value in d.gains.params().items():
        assert d.params.float_value(name) == pytest.approx(value, rel=1e-6)
    assert d.params.float_value("PID_ROLL_ANG_P") > 0.5  # not the firmware's 0.15
    text = d.report.text()
    assert "controller gains" in text and "--bandwidth-hz" in text
    assert (
        d.report.to_dict()["gains"]["params"]["PID_ROLL_ANG_P"]
        == d.gains.params()["PID_ROLL_ANG_P"]
    )
    assert report_lines(d.gains)[0].startswith("controller gains")


def test_normalised_gains_are_the_physical_ones_in_command_units() -> None:
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    # the same targets (the default rule's authority cap differs: the forms' authorities do)
    phys = design_mixer(af, bandwidth_hz=(1.2, 0.8))
    norm = design_mixer(af, normalised=True, bandwidth_hz=(1.2, 0.8))
    assert phys.gains is not None and norm.gains is not None
    assert phys.gains.torque_per_unit_nm == (1.0, 1.0, 1.0)
    for k, (a, b) in enumerate(zip(phys.gains.loops, norm.gains.loops, strict=True)):
        unit = norm.gains.torque_per_unit_nm[["roll", "pitch", "yaw"].index(a.axis)]
        assert b.p * unit == pytest.approx(a.p, rel=1e-9), k
    # one unit of Qx command gives about the normalising unit of torque at hover
    assert norm.gains.torque_per_unit_nm[0] == pytest.approx(norm.units[3], rel=0.3)


def test_fixed_wing_keeps_the_firmware_defaults() -> None:
    d = design_mixer(load_airframe(AIRFRAMES / "fixedwing_aetr.yaml"), normalised=True)
    assert d.gains is None and d.gains_note and "defaults" in d.gains_note
    assert "PID_ROLL_ANG_P" not in d.params
    assert "controller gains: firmware defaults" in d.report.text()


def test_no_inertia_is_estimated_and_said() -> None:
    d = design_mixer(load_airframe(AIRFRAMES / "roscopter_multirotor_frame_config.yaml"))
    assert d.gains is not None and d.gains.inertia_estimated
    assert any("estimated" in line for line in d.gains.how)


def test_cli_writes_gains_set_overrides_and_target_changes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from flightmix.cli import main

    af = str(AIRFRAMES / "quad_x.yaml")
    out = tmp_path / "q.yaml"
    assert main(["design", af, "-o", str(out), "--set", "PID_ROLL_ANG_P=3"]) == 0
    err = capsys.readouterr().err
    assert "check:" not in err  # the file passes flightmix check
    p = load_params(out)
    assert p.float_value("PID_ROLL_ANG_P") == pytest.approx(3.0)
    default_pitch = p.float_value("PID_PITCH_ANG_P")
    out2 = tmp_path / "q2.yaml"
    assert main(["design", af, "-o", str(out2), "--bandwidth-hz", "0.8,0.5"]) == 0
    capsys.readouterr()
    assert load_params(out2).float_value("PID_PITCH_ANG_P") < default_pitch
    assert main(["design", af, "--bandwidth-hz", "9"]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "--bandwidth-hz" in lines[0] and "at most" in lines[0]


# -- flights ------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", EXAMPLES)
def test_every_example_flies_the_four_scenarios_on_its_own_file(name: str) -> None:
    af = load_airframe(AIRFRAMES / f"{name}.yaml")
    d = design_mixer(af)
    for sc in SCENARIOS:
        r = simulate(d.params, af, builtin_scenario(sc))
        assert r.verdict == "flew", (name, sc, r.reason)


def test_designed_gains_hold_a_cg_offset_the_defaults_and_a_wrong_lag_do_not() -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    d = design_mixer(af)
    offset = sim_vehicle(af).varied(cg_offset_m=(0.01, 0.0, 0.0))
    step = builtin_scenario("roll-step")
    r = simulate(d.params, af, step, vehicle=offset)
    assert r.verdict == "flew", r.reason
    soft = d.params.updated(load_params_defaults())  # the firmware's 0.15 N m/rad
    r = simulate(soft, af, step, vehicle=offset)
    assert r.verdict == "crashed"
    # gains placed for motors six times faster than the vehicle's: the criteria say no
    fast = design_gains([0.015, 0.015, 0.028], [20.0, 20.0, 20.0], 0.005)
    r = simulate(d.params.updated(fast.params()), af, step)
    assert r.verdict != "flew"
    assert any("overshoot" in c.name and not c.passed for c in r.criteria)


def test_monte_carlo_short_no_crash_where_defaults_crash() -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    d = design_mixer(af)
    mc = monte_carlo(d.params, af, builtin_scenario("hover"), 10, seed=1, workers=1)
    assert mc.flown == 10  # every criterion, not only "no crash"
    soft = d.params.updated(load_params_defaults())
    mc = monte_carlo(soft, af, builtin_scenario("hover"), 10, seed=1, workers=1)
    assert any(o.verdict == "crashed" for o in mc.outcomes)


def load_params_defaults() -> dict[str, float]:
    """The firmware's default PID gains (the schema)."""
    from flightmix.params._schema import SCHEMA

    return {
        n: float(s.default) for n, s in SCHEMA.items() if n.startswith("PID_") and n != "PID_TAU"
    }
