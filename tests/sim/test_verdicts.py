"""Each verdict of ``flightmix sim`` on a real set-up: the "no"s on broken ones (a heavier
vehicle, the wrong airframe, reversed spins, swapped outputs, reversed surfaces, a failed motor),
the refusals before flying, and the "yes" on the good ones; Monte-Carlo from the command line.

The broken airframes are the examples with one thing changed, made in each test from the
example file (so they follow the examples).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import design_mixer
from flightmix.errors import ScenarioError
from flightmix.formats._flightmix_file import load_airframe, loads_airframe
from flightmix.params import save_params
from flightmix.sim import Event, Scenario, builtin_scenario, simulate
from flightmix.sim._montecarlo import monte_carlo, variant_seed
from flightmix.sim._preflight import check_scenario_fits, preflight
from flightmix.sim._verdict import VERDICTS, held_max

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
PARAMS = ROOT / "examples" / "params"


def _text(name: str) -> str:
    return (AIRFRAMES / f"{name}.yaml").read_text(encoding="utf-8")


def _variant(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _designed(tmp_path: Path, airframe: str, *extra: str) -> Path:
    out = tmp_path / f"{airframe}{'-'.join(('', *extra))}.yaml"
    assert main(["design", str(AIRFRAMES / f"{airframe}.yaml"), "-o", str(out), *extra]) == 0
    return out


def _sim(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, dict[str, Any], str]:
    capsys.readouterr()
    code = main(["sim", *args, "--json"])
    cap = capsys.readouterr()
    out = json.loads(cap.out) if cap.out.strip() else {}
    return code, out, cap.err


def _reversed_spins(text: str) -> str:
    return (
        text.replace("spin: CCW", "spin: @")
        .replace("spin: CW", "spin: CCW")
        .replace("spin: @", "spin: CW")
    )


# -- the criteria themselves -------------------------------------------------------------------
def test_held_max_is_the_level_held_for_the_window() -> None:
    y = np.array([0.0, 9.0, 0.0, 4.0, 5.0, 4.5, 0.0])
    assert held_max(y, 1) == 9.0  # a one-sample spike
    assert held_max(y, 3) == 4.0  # held for three samples
    assert held_max(y, 10) == 0.0  # shorter than the window: its minimum
    assert held_max(np.zeros(0), 3) == 0.0


def test_good_hover_reports_every_criterion_it_passed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _designed(tmp_path, "hex_x")
    code, out, _ = _sim(capsys, str(p), "--airframe", str(AIRFRAMES / "hex_x.yaml"))
    assert code == 0 and out["verdict"] == "flew" and out["checked"] is True
    names = {c["name"]: c for c in out["criteria"]}
    assert names["highest point"]["passed"] and names["highest point"]["unit"] == "m"
    reach = names["time to reach 2 m (within 0.3 m)"]
    assert reach["passed"] and 0.0 < reach["value"] < reach["limit"] == 6.0
    assert names["horizontal drift"]["judged"] and names["horizontal drift"]["passed"]
    assert all(c["passed"] for c in out["criteria"])
    assert out["airframe"] == "hex-x" and out["scenario"] == "hover"


# -- did-not-take-off --------------------------------------------------------------------------
def test_heavier_vehicle_did_not_take_off_without_flying(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The hex designed for 2.6 kg, flown at 14 kg: its rotors give 127 N for 137 N."""
    p = _designed(tmp_path, "hex_x")
    heavy = _variant(tmp_path, "heavy", _text("hex_x").replace("mass_kg: 2.6", "mass_kg: 14.0"))
    code, out, err = _sim(capsys, str(p), "--airframe", str(heavy))
    assert code == 1 and out["verdict"] == "did-not-take-off"
    assert "not flown" in out["reason"] and "N upward" in out["reason"]
    (lift,) = out["criteria"]
    assert not lift["passed"] and lift["unit"] == "N" and lift["value"] < lift["limit"]
    assert err.count("\n") == 1 and "did-not-take-off" in err


def test_heavy_but_liftable_vehicle_in_flight(tmp_path: Path) -> None:
    """A vehicle that can just lift itself but never gets up: judged in flight, not before."""
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    params = design_mixer(af).params
    heavy = loads_airframe(_text("hex_x").replace("mass_kg: 2.6", "mass_kg: 12.6"))
    r = simulate(params, heavy, builtin_scenario("hover"))
    assert r.verdict in ("did-not-take-off", "lost-control"), r.reason
    assert not r.flew


def test_board_refusing_to_arm_did_not_take_off() -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    r = simulate(
        design_mixer(af).params.updated({"FAILSAFE_THR": -1.0}), af, builtin_scenario("hover")
    )
    assert r.verdict == "did-not-take-off" and "FAILSAFE_THR" in (r.reason or "")


# -- refused before flying, and flown anyway ---------------------------------------------------
def test_hex_mixer_on_the_quad_airframe_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _designed(tmp_path, "hex_x")
    quad = str(AIRFRAMES / "quad_x.yaml")
    capsys.readouterr()
    assert main(["sim", str(p), "--airframe", quad]) == 2
    err = capsys.readouterr().err
    assert "airframe-output" in err and "--no-check" in err and "not flown" in err
    code, out, _ = _sim(capsys, str(p), "--airframe", quad, "--no-check")
    assert code == 1 and out["verdict"] in ("lost-control", "crashed") and not out["checked"]
    capsys.readouterr()
    main(["sim", str(p), "--airframe", quad, "--no-check"])
    assert "UNCHECKED" in capsys.readouterr().out.splitlines()[0]


def test_reversed_spins_refused_and_yaw_runs_away(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _designed(tmp_path, "hex_x")
    rev = _variant(tmp_path, "rev", _reversed_spins(_text("hex_x")))
    capsys.readouterr()
    assert main(["sim", str(p), "--airframe", str(rev), "--scenario", "yaw-step"]) == 2
    assert "airframe-spin-reversed" in capsys.readouterr().err
    code, out, _ = _sim(
        capsys, str(p), "--airframe", str(rev), "--scenario", "yaw-step", "--no-check"
    )
    assert code == 1 and out["verdict"] == "lost-control"
    rate = next(c for c in out["criteria"] if c["name"].startswith("body rate held"))
    assert not rate["passed"] and rate["value"] > 10.0


def test_swapped_outputs_refused_and_crash(capsys: pytest.CaptureFixture[str]) -> None:
    swapped = str(PARAMS / "quad_x-swapped.yaml")
    quad = str(AIRFRAMES / "quad_x.yaml")
    capsys.readouterr()
    assert main(["sim", swapped, "--airframe", quad]) == 2
    code, out, _ = _sim(capsys, swapped, "--airframe", quad, "--no-check", "--duration", "4")
    assert code == 1 and out["verdict"] in ("crashed", "lost-control")


def test_multirotor_scenarios_refuse_a_fixed_wing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = _designed(tmp_path, "fixedwing_sim", "--normalised")
    plane = str(AIRFRAMES / "fixedwing_sim.yaml")
    for scenario in ("hover", "roll-step", "motor-failure"):
        capsys.readouterr()
        assert main(["sim", str(p), "--airframe", plane, "--scenario", scenario]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "lift rotors" in err and "fw-roll-step" in err
    with pytest.raises(ScenarioError, match="fixed wing"):
        check_scenario_fits(
            builtin_scenario("fw-roll-step"), load_airframe(AIRFRAMES / "hex_x.yaml")
        )


# -- fixed wings -------------------------------------------------------------------------------
@pytest.mark.parametrize("scenario", ["fw-roll-step", "fw-pitch-step", "fw-yaw-step"])
def test_fixed_wing_steps_answer_and_a_reversed_surface_does_not(
    tmp_path: Path, scenario: str
) -> None:
    plane = load_airframe(AIRFRAMES / "fixedwing_sim.yaml")
    params = design_mixer(plane, normalised=True).params
    good = simulate(params, plane, builtin_scenario(scenario))
    assert good.flew, good.reason
    (answer,) = [c for c in good.criteria if "answer" in c.name]
    assert answer.value is not None and answer.value > 0.05
    axis = {"fw-roll-step": 0, "fw-pitch-step": 1, "fw-yaw-step": 2}[scenario]
    unit = ["0.0", "0.0", "0.0"]
    text = _text("fixedwing_sim")
    # the surface's linkage reversed in the aero block: the board's mixer does not change
    sign = {0: "0.6981317", 1: "-0.6981317", 2: "-0.6981317"}[axis]
    unit[axis] = sign
    flipped = list(unit)
    flipped[axis] = sign[1:] if sign.startswith("-") else "-" + sign
    old = "rad_per_unit: [" + ", ".join(unit) + "]"
    assert old in text
    broken = loads_airframe(text.replace(old, "rad_per_unit: [" + ", ".join(flipped) + "]"))
    bad = simulate(params, broken, builtin_scenario(scenario))
    assert bad.verdict == "lost-control" and "answer" in (bad.reason or "")
    (answer,) = [c for c in bad.criteria if "answer" in c.name]
    assert answer.value is not None and answer.value < 0.0


def test_vtail_reversed_ruddervators_refused_then_lose_control(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    board = tmp_path / "vtail.yaml"
    assert main(["params", "--mixer", "vtail", "-o", str(board)]) == 0
    text = _text("vtail")
    good = str(AIRFRAMES / "vtail.yaml")
    code, out, _ = _sim(capsys, str(board), "--airframe", good, "--scenario", "fw-pitch-step")
    assert code == 0 and out["verdict"] == "flew"
    rev = _variant(
        tmp_path,
        "vtail-rev",
        text.replace("[0, -2.0, 1.2]", "[0, 2.0, -1.2]").replace(
            "[0, 2.0, 1.2]", "[0, -2.0, -1.2]"
        ),
    )
    capsys.readouterr()
    assert main(["sim", str(board), "--airframe", str(rev), "--scenario", "fw-pitch-step"]) == 2
    for scenario in ("fw-pitch-step", "fw-yaw-step"):
        code, out, _ = _sim(
            capsys, str(board), "--airframe", str(rev), "--scenario", scenario, "--no-check"
        )
        assert code == 1 and out["verdict"] == "lost-control", out["reason"]


def test_quadplane_flies_the_multirotor_scenarios_on_its_lift_rotors(tmp_path: Path) -> None:
    af = load_airframe(AIRFRAMES / "quadplane.yaml")
    params = design_mixer(af).params
    pre = preflight(params, af, builtin_scenario("hover"))
    assert pre.lift is not None and pre.lift.passed
    r = simulate(params, af, builtin_scenario("hover").with_duration(6.0))
    assert r.verdict != "not-applicable"


# -- a failed motor ----------------------------------------------------------------------------
def test_failed_motor_on_the_intact_mixer_crashes() -> None:
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    r = simulate(design_mixer(af).params, af, builtin_scenario("motor-failure"))
    assert r.verdict == "crashed" and r.crash_t_s is not None and r.crash_t_s > 3.0


def test_failed_motor_with_the_degraded_mixer_holds_attitude_but_spins(tmp_path: Path) -> None:
    """hex X, rotor 0 dead from the start: the design for the rotors left (yaw given up) holds
    the altitude and the attitude but spins, and the verdict says so; the intact design with
    the same dead rotor tips over at lift-off (53 deg, never 0.5 m up)."""
    from flightmix.params import load_params

    deg = tmp_path / "degraded.yaml"
    af_path = str(AIRFRAMES / "hex_x.yaml")
    assert main(["design", af_path, "--failed", "0", "--give-up", "Qz", "-o", str(deg)]) == 0
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    base = builtin_scenario("hover")
    dead = Scenario(
        "hover-rotor0-dead", base.duration_s, base.initial,
        (*base.events, Event(0.0, "motor", {"output": 0, "thrust": 0.0})), vehicle="multirotor",
    )  # fmt: skip
    r = simulate(load_params(deg), af, dead)
    crit = {c.name: c for c in r.criteria}
    assert r.verdict == "lost-control" and "body rate" in (r.reason or "")
    assert crit["largest tilt while airborne"].passed and crit["highest point"].passed
    assert crit["altitude off 2 m from 1 s after reaching it"].passed
    assert not crit["yaw-rate error held for 1 s"].passed
    intact = simulate(design_mixer(af).params, af, dead)
    assert intact.verdict in ("did-not-take-off", "crashed"), intact.reason


# -- not-applicable, unknown names -------------------------------------------------------------
def test_a_scenario_that_never_arms_is_not_applicable() -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    idle = Scenario("idle", 1.0, events=(Event(0.0, "rc", {"us": [1500] * 8}),))
    r = simulate(design_mixer(af).params, af, idle)
    assert r.verdict == "not-applicable" and r.verdict in VERDICTS and not r.flew


def test_mistyped_scenario_gets_did_you_mean(capsys: pytest.CaptureFixture[str]) -> None:
    capsys.readouterr()
    code = main(
        ["sim", "quad_x", "--airframe", str(AIRFRAMES / "quad_x.yaml"), "--scenario", "hovr"]
    )
    err = capsys.readouterr().err
    assert code == 2 and "did you mean 'hover'?" in err and err.count("\n") == 1


# -- Monte-Carlo -------------------------------------------------------------------------------
TUNED = {
    "PID_ROLL_ANG_P": 2.0, "PID_PITCH_ANG_P": 2.0, "PID_ROLL_ANG_D": 0.25, "PID_PITCH_ANG_D": 0.25,
    "PID_ROLL_ANG_I": 0.5, "PID_PITCH_ANG_I": 0.5, "PID_YAW_RATE_P": 0.2,
}  # fmt: skip
SOFT = {"PID_ROLL_ANG_P": 0.05, "PID_PITCH_ANG_P": 0.05, "PID_ROLL_ANG_D": 0.005,
        "PID_PITCH_ANG_D": 0.005, "PID_ROLL_ANG_I": 0.0, "PID_PITCH_ANG_I": 0.0}  # fmt: skip


def test_monte_carlo_command_line_counts_and_names_failures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    good = tmp_path / "good.yaml"
    save_params(design_mixer(af).params.updated(TUNED), good)
    quad = str(AIRFRAMES / "quad_x.yaml")
    code, out, _ = _sim(
        capsys,
        str(good),
        "--airframe",
        quad,
        "--monte-carlo",
        "4",
        "--seed",
        "2",
        "--duration",
        "4",
    )
    assert code == 0 and out["n"] == 4 and out["flown"] == 4 and out["failures"] == []
    assert out["verdicts"] == {"flew": 4} and out["seed"] == 2
    assert {w["name"] for w in out["worst"]} >= {"highest point", "body rate held for 0.5 s"}
    soft = tmp_path / "soft.yaml"
    save_params(design_mixer(af).params.updated(SOFT), soft)
    run = [str(soft), "--airframe", quad, "--monte-carlo", "4", "--seed", "2", "--duration", "4"]
    code, out, err = _sim(capsys, *run)
    assert code == 1 and out["flown"] < 4 and len(out["failures"]) == 4 - out["flown"]
    assert "--variant" in err and err.count("\n") == 1
    # a failure flown again alone gives the same verdict
    first = out["failures"][0]
    code, one, _ = _sim(capsys, *run, "--variant", str(first["variant"]))
    assert code == 1 and one["verdict"] == first["verdict"] and one["reason"] == first["reason"]
    assert one["variant"] == first["variant"] and one["seed"] == 2


def test_monte_carlo_variants_are_their_own_draws() -> None:
    assert variant_seed(3, 0) != variant_seed(3, 1) != variant_seed(4, 1)
    assert variant_seed(3, 7) == variant_seed(3, 7)


def test_monte_carlo_bad_arguments(capsys: pytest.CaptureFixture[str]) -> None:
    quad = str(AIRFRAMES / "quad_x.yaml")
    for extra in (
        ["--monte-carlo", "0"],
        ["--variant", "1"],
        ["--monte-carlo", "3", "--variant", "3"],
        ["--monte-carlo", "3", "-o", "x.csv"],
    ):
        capsys.readouterr()
        assert main(["sim", "quad_x", "--airframe", quad, *extra]) == 2, extra
        assert capsys.readouterr().err.count("\n") == 1


def test_dask_engine_on_a_local_cluster_gives_the_local_flights() -> None:
    distributed = pytest.importorskip("distributed")
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    params = design_mixer(af).params.updated(TUNED)
    sc = builtin_scenario("hover").with_duration(2.0)
    local = monte_carlo(params, af, sc, 4, seed=9, workers=1)
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                 dashboard_address=None) as cluster,
        distributed.Client(cluster),
    ):  # fmt: skip
        remote = monte_carlo(params, af, sc, 4, seed=9, engine="dask")
    assert [(o.index, o.verdict, o.reason) for o in remote.outcomes] == [
        (o.index, o.verdict, o.reason) for o in local.outcomes
    ]
    assert [[c.value for c in o.criteria] for o in remote.outcomes] == [
        [c.value for c in o.criteria] for o in local.outcomes
    ]
    assert math.isclose(remote.fraction, local.fraction)
