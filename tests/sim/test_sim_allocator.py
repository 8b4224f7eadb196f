"""``simulate(allocator=...)`` / ``flightmix sim --allocator``: the same scenario flown with each
allocation strategy driving the motors (the firmware default untouched)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flightmix.alloc._strategies import STRATEGY_NAMES
from flightmix.analysis._allocation import vehicle_of_params
from flightmix.cli import main
from flightmix.design import Airframe, design_mixer
from flightmix.errors import SimError
from flightmix.formats._flightmix_file import load_airframe
from flightmix.params import save_params
from flightmix.params._paramset import ParamSet
from flightmix.sim import Event, Scenario, builtin_scenario, simulate
from flightmix.sim._scenario import motor_failure

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
ARMABLE = {"FAILSAFE_THR": 0.3}
ARRAYS = ("t_s", "position_m", "quaternion", "rates_rad_s", "u", "raw", "omega_rad_s")


@pytest.fixture(scope="module")
def quad() -> Airframe:
    return load_airframe(AIRFRAMES / "quad_x.yaml")


@pytest.fixture(scope="module")
def quad_params(quad: Airframe) -> ParamSet:
    return design_mixer(quad).params.updated(ARMABLE)


def test_firmware_default_is_the_same_flight_bit_for_bit(
    quad: Airframe, quad_params: ParamSet, tmp_path: Path
) -> None:
    hover = builtin_scenario("hover").with_duration(2.0)
    a = simulate(quad_params, quad, hover)
    b = simulate(quad_params, quad, hover, allocator="firmware")
    for name in ARRAYS:
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.allocator == b.allocator == "firmware"
    # and on the command line, the trace files are the same bytes
    p = tmp_path / "quad.yaml"
    save_params(quad_params, p)
    af = str(AIRFRAMES / "quad_x.yaml")
    common = ["sim", str(p), "--airframe", af, "--duration", "2"]
    assert main([*common, "-o", str(tmp_path / "a.csv")]) == 0
    assert main([*common, "--allocator", "firmware", "-o", str(tmp_path / "b.csv")]) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


@pytest.mark.parametrize("name", STRATEGY_NAMES)
def test_each_strategy_hovers_the_designed_quad(
    name: str, quad: Airframe, quad_params: ParamSet
) -> None:
    r = simulate(quad_params, quad, builtin_scenario("hover").with_duration(3.0), allocator=name)
    assert r.flew, r.reason
    assert r.allocator == name and r.to_json()["allocator"] == name
    alt = -r.position_m[-1, 2]
    tilt = r.metrics["max_tilt_rad"]
    print(f"{name}: altitude after 3 s {alt:.3f} m, max tilt {np.degrees(tilt):.2f} deg")
    assert 1.5 < alt < 2.5 and tilt < np.radians(5.0)
    # The motors deliver the controller's wrench: the raw outputs through the mixer's motor
    # model (at BATT_VOLT_MAX: the sensed voltage sags a little) give u's Fz, Qx, Qy, Qz.
    veh = vehicle_of_params(quad_params)
    airborne = np.flatnonzero(r.position_m[:, 2] < -0.5)
    raw = r.raw[airborne][:, list(veh.motor_columns)]
    assert veh.motor_model is not None
    got = veh.motor_model.omega_squared(raw) @ veh.motor_effectiveness[2:6].T
    want = r.u[airborne, 2:6]
    err = np.abs(got[:, 0] - want[:, 0]) / np.abs(want[:, 0])
    print(f"  thrust delivered vs commanded: {100 * err.max():.2f} % at most")
    assert err.max() < 0.05


def test_unknown_allocator_is_one_line_exit_2(
    quad_params: ParamSet, quad: Airframe, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SimError, match="unknown allocation strategy 'pid'"):
        simulate(quad_params, quad, builtin_scenario("hover"), allocator="pid")
    p = tmp_path / "quad.yaml"
    save_params(quad_params, p)
    code = main(["sim", str(p), "--airframe", str(AIRFRAMES / "quad_x.yaml"), "--allocator", "pid"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith("flightmix: error: --allocator: unknown allocation strategy 'pid'")


def test_json_records_the_allocator(
    quad_params: ParamSet, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "quad.yaml"
    save_params(quad_params, p)
    af = str(AIRFRAMES / "quad_x.yaml")
    code = main(["sim", str(p), "--airframe", af, "--duration", "1", "--allocator", "px4",
                 "--json"])  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["allocator"] == "px4" and out["verdict"] == "flew"
    assert main(["sim", str(p), "--airframe", af, "--duration", "1", "--allocator", "optimal"]) == 0
    assert "allocator optimal" in capsys.readouterr().out.splitlines()[0]


def test_only_px4_and_optimal_are_told_of_a_failure(quad: Airframe, quad_params: ParamSet) -> None:
    sc = motor_failure(output=2, t_s=2.0).with_duration(2.1)
    k = round(2.05 * 500)
    for name in STRATEGY_NAMES:
        r = simulate(quad_params, quad, sc, allocator=name)
        before, after = r.raw[k - 30, 2], r.raw[k, 2]
        print(f"{name}: output 2 before {before:.3f}, after the failure {after:.3f}")
        assert before > 0.2
        if name in ("px4", "optimal"):
            assert after == 0.0  # told: commanded off
        else:
            assert after >= 0.1  # not told: still commanded (at least idle)


def test_hex_motor_failure_no_strategy_flies() -> None:
    # An alternating (PNPNPN) hex X is not controllable after a rotor failure (Du, Quan, Cai
    # 2015): no strategy saves it, told of the failure or not. (With the soft gains designs had
    # before the loop-gain boost, the told optimal allocator lasted longer than the firmware's
    # mix; with the stiffer designed gains the firmware's lasts longer: which one does depends
    # on the gains, that none flies does not.)
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    p = design_mixer(af).params.updated(ARMABLE)
    sc = motor_failure(0).with_duration(4.5)
    fw = simulate(p, af, sc)
    opt = simulate(p, af, sc, allocator="optimal")
    print(f"hex X motor 0 failure: firmware crashed at {fw.crash_t_s}, optimal at {opt.crash_t_s}")
    assert fw.verdict == "crashed" and opt.verdict == "crashed"


def test_allocator_on_a_fixed_wing_is_refused() -> None:
    af = load_airframe(AIRFRAMES / "fixedwing_aetr.yaml")
    p = design_mixer(af).params.updated(ARMABLE)
    with pytest.raises(SimError, match="allocator optimal"):
        simulate(p, af, builtin_scenario("hover").with_duration(0.1), allocator="optimal")


def test_a_parameter_change_keeps_the_failure_told(quad: Airframe, quad_params: ParamSet) -> None:
    base = motor_failure(output=2, t_s=2.0)
    events = (*base.events, Event(2.02, "set", {"PID_YAW_RATE_P": 0.2}))
    sc = Scenario("failure-then-set", initial=base.initial, events=events, duration_s=2.1)
    r = simulate(quad_params, quad, sc, allocator="optimal")
    k = round(2.05 * 500)
    assert r.raw[k - 30, 2] > 0.2 and r.raw[k, 2] == 0.0
