"""The flight simulator against closed-form answers, and its files and command line.

Measured errors are printed (``pytest -s``) and asserted with margins.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import Airframe, AirframeError, design_mixer
from flightmix.design._maths import GRAVITY, omega_for_voltage
from flightmix.errors import FlightmixError, ScenarioError, SimError
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model import _actuator_tables as tb
from flightmix.params._paramset import ParamSet
from flightmix.sim import Scenario, builtin_scenario, sim_vehicle, simulate
from flightmix.sim import _cycle as cy
from flightmix.sim import _physics as ph
from flightmix.sim._scenario import InitialState
from flightmix.sim._scenario_file import load_scenario, loads_scenario
from flightmix.sim._trace import trace_columns

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
SCENARIOS = ROOT / "examples" / "scenarios"
ARMABLE = {"FAILSAFE_THR": 0.3}
#: Angle-loop gains for the example quad in the physical units (N m) of a designed mixer: the
#: firmware's defaults (0.15 N m/rad) are too soft to hold a CG offset of a centimetre.
TUNED = {
    "PID_ROLL_ANG_P": 2.0, "PID_PITCH_ANG_P": 2.0, "PID_ROLL_ANG_D": 0.25, "PID_PITCH_ANG_D": 0.25,
    "PID_ROLL_ANG_I": 0.5, "PID_PITCH_ANG_I": 0.5, "PID_YAW_RATE_P": 0.2,
}  # fmt: skip


def _frame(name: str) -> Airframe:
    return load_airframe(AIRFRAMES / f"{name}.yaml")


def _params(af: Airframe) -> ParamSet:
    return design_mixer(af).params.updated(ARMABLE)


@pytest.fixture(scope="module")
def quad() -> Airframe:
    return _frame("quad_x")


# -- the motor model is the one the mixer inverts ----------------------------------------------
def test_kernel_rotor_speed_is_the_design_motor_model(quad: Airframe) -> None:
    veh = sim_vehicle(quad)
    worst = 0.0
    for volts in (0.0, 0.05, 1.0, 7.3, 12.0, 16.8):
        want = omega_for_voltage(quad.propeller, quad.motor, quad.air_density, volts)
        got = ph.steady_omega(veh.rotors, 0, volts)
        worst = max(worst, abs(got - want) / max(want, 1.0))
    print(f"rotor speed vs maths.omega_for_voltage: {worst:.2e} relative")
    assert worst < 1e-12


# -- free fall -------------------------------------------------------------------------------
def test_free_fall_without_drag(quad: Airframe) -> None:
    af = dataclasses.replace(quad, body_drag_area_m2=0.0)
    z0 = -20.0
    sc = Scenario("fall", 1.5, InitialState(position_m=(0.0, 0.0, z0)))
    r = simulate(_params(af), af, sc)
    want = z0 + 0.5 * GRAVITY * r.t_s**2
    err = float(np.abs(r.position_m[:, 2] - want).max())
    verr = float(np.abs(r.velocity_m_s[:, 2] - GRAVITY * r.t_s).max())
    print(f"free fall: max |z - (z0 + g t^2/2)| = {err:.2e} m, max |vz - g t| = {verr:.2e} m/s")
    assert err < 1e-9 and verr < 1e-9
    assert r.flew  # still in the air at 1.5 s
    drop = simulate(_params(af), af, builtin_scenario("drop"))
    t_hit = math.sqrt(2 * 20.0 / GRAVITY)
    assert drop.verdict == "crashed" and "ground impact" in (drop.reason or "")
    assert drop.crash_t_s is not None and abs(drop.crash_t_s - t_hit) < 2.5e-3


def test_drag_slows_the_fall(quad: Airframe) -> None:
    r = simulate(_params(quad), quad, Scenario("fall", 1.5, InitialState((0.0, 0.0, -20.0))))
    assert r.velocity_m_s[-1, 2] < GRAVITY * r.t_s[-1] - 1e-3


# -- a constant torque on a known inertia --------------------------------------------------------
@pytest.mark.parametrize(
    ("axis", "inertia"), [(0, (0.02, 0.03, 0.05)), (1, (0.02, 0.03, 0.05)), (2, (0.02, 0.03, 0.05))]
)
def test_constant_torque_on_known_inertia(axis: int, inertia: tuple[float, float, float]) -> None:
    torque = [0.0, 0.0, 0.0]
    torque[axis] = 0.1
    surf = np.zeros((1, tb.N_SURF_COLS))
    surf[0, tb.S_TORQUE : tb.S_TORQUE + 3] = torque
    rot = np.zeros((0, tb.N_ROTOR_COLS))
    x = np.zeros(14)
    x[2] = -100.0
    x[6] = 1.0
    x[13] = 1.0  # the surface already at full deflection, held there
    st = np.zeros(ph.N_STATUS)
    par = np.zeros(ph.N_PARAMS)
    par[ph.P_MASS] = 1.0
    par[ph.P_SERVO_RATE] = 1.0
    jmat = np.diag(inertia)
    t_end, n = 1.0, 1000
    ph.integrate(
        x,
        st,
        np.zeros(1),
        np.ones(1),
        rot,
        surf,
        par,
        jmat,
        np.linalg.inv(jmat),
        np.ones(1),
        n,
        t_end / n,
    )
    alpha = 0.1 / inertia[axis]
    rate_err = abs(x[10 + axis] - alpha * t_end) / (alpha * t_end)
    angle = 0.5 * alpha * t_end**2  # rotation about a fixed principal axis
    half = x[7 + axis]
    got_angle = 2.0 * math.atan2(half, x[6])
    angle_err = abs(got_angle - angle) / angle
    print(f"constant torque axis {axis}: rate error {rate_err:.1e}, angle error {angle_err:.1e}")
    assert rate_err < 1e-12 and angle_err < 1e-9
    others = [x[10 + k] for k in range(3) if k != axis]
    assert max(abs(v) for v in others) < 1e-15


def test_full_inertia_tensor_couples_axes() -> None:
    """With a product of inertia, a pure roll torque gives dw/dt = J^-1 tau (at rest)."""
    jmat = np.array([[0.02, 0.0, 0.004], [0.0, 0.03, 0.0], [0.004, 0.0, 0.05]])
    surf = np.zeros((1, tb.N_SURF_COLS))
    surf[0, tb.S_TORQUE] = 0.1
    x = np.zeros(14)
    x[2], x[6], x[13] = -100.0, 1.0, 1.0
    par = np.zeros(ph.N_PARAMS)
    par[ph.P_MASS], par[ph.P_SERVO_RATE] = 1.0, 1.0
    dt = 1e-5
    ph.integrate(
        x,
        np.zeros(ph.N_STATUS),
        np.zeros(1),
        np.ones(1),
        np.zeros((0, tb.N_ROTOR_COLS)),
        surf,
        par,
        jmat,
        np.linalg.inv(jmat),
        np.ones(1),
        1,
        dt,
    )
    want = np.linalg.solve(jmat, [0.1, 0.0, 0.0]) * dt
    assert np.allclose(x[10:13], want, rtol=1e-6, atol=1e-15)
    assert x[12] < 0.0  # +Jxz entry: positive roll torque drives a negative yaw rate


# -- hover equilibrium of designed airframes ---------------------------------------------------
@pytest.mark.parametrize("name", ["quad_x", "hex_x", "octo_x"])
def test_hover_equilibrium_thrust_equals_weight(name: str) -> None:
    af = dataclasses.replace(_frame(name), battery_resistance_ohm=0.0)
    r = simulate(_params(af), af, builtin_scenario("hover"))
    assert r.flew, r.reason
    veh = sim_vehicle(af)
    last = r.t_s >= r.t_s[-1] - 1.0
    thrust = (veh.rotors[:, tb.R_KT] * r.omega_rad_s[last] ** 2).sum(axis=1)
    rel = abs(float(thrust.mean()) - af.mass_kg * GRAVITY) / (af.mass_kg * GRAVITY)
    alt = -r.position_m[-1, 2]
    vz = r.velocity_m_s[-1, 2]
    print(f"{name} hover: thrust/weight - 1 = {rel:.2e}, altitude {alt:.3f} m, vz {vz:.1e}")
    assert rel < 5e-3
    assert abs(alt - 2.0) < 0.15 and abs(r.velocity_m_s[-1, 2]) < 0.05
    # the rotor speeds are the motor model's at the pulse widths the board emits for the raw
    # outputs (whole microseconds, as the ESC reads them) and the battery voltage
    raw = r.raw[-1, list(r.motor_outputs)]
    want = [
        omega_for_voltage(
            af.propeller, af.motor, af.air_density,
            cy.motor_command_from_pwm(cy.pulse_width_us(c)) * af.battery_max_v,
        )
        for c in raw
    ]  # fmt: skip
    assert np.allclose(r.omega_rad_s[-1], want, rtol=2e-3)


# -- sign conventions ------------------------------------------------------------------------
def test_roll_step_rolls_right_side_down_and_drifts_right(quad: Airframe) -> None:
    r = simulate(_params(quad), quad, builtin_scenario("roll-step"))
    assert r.flew
    assert abs(r.final["euler_rad"][0] - 0.2) < 0.01
    assert r.final["position_m"][1] > 5.0  # right
    step = r.metrics["steps"][0]
    assert step["signal"] == "roll" and 0.1 < step["rise_time_s"] < 1.0
    # at the step the left rotors (outputs 2, 3: y < 0) speed up to roll right
    k = round(2.02 * r.rate_hz)
    assert r.raw[k, 2] > r.raw[k, 0] and r.raw[k, 3] > r.raw[k, 1]


def test_pitch_step_raises_the_nose_and_drifts_back(quad: Airframe) -> None:
    r = simulate(_params(quad), quad, builtin_scenario("pitch-step"))
    assert r.flew and abs(r.final["euler_rad"][1] - 0.2) < 0.01
    assert r.final["position_m"][0] < -5.0


def test_yaw_rate_step_turns_nose_right(quad: Airframe) -> None:
    r = simulate(_params(quad), quad, builtin_scenario("yaw-step"))
    assert r.flew and abs(r.final["rates_rad_s"][2] - 0.5) < 0.02
    assert r.metrics["steps"][0]["final"] == pytest.approx(0.5, abs=0.02)


# -- a wrong parameter set crashes --------------------------------------------------------------
def test_two_swapped_motor_outputs_crash_the_correct_set_flies(quad: Airframe) -> None:
    good = _params(quad)
    swapped = {}
    for a in range(10):
        swapped[f"PRI_MIXER_{a}_0"] = good.float_value(f"PRI_MIXER_{a}_1")
        swapped[f"PRI_MIXER_{a}_1"] = good.float_value(f"PRI_MIXER_{a}_0")
    assert simulate(good, quad, builtin_scenario("hover")).flew
    bad = simulate(good.updated(swapped), quad, builtin_scenario("hover"))
    assert bad.verdict == "crashed" and bad.crash_t_s is not None and bad.crash_t_s < 5.0


def test_default_failsafe_throttle_refuses_to_arm(quad: Airframe) -> None:
    # design writes a valid FAILSAFE_THR; the firmware default (-1) refuses to arm
    params = design_mixer(quad).params.updated({"FAILSAFE_THR": -1.0})
    r = simulate(params, quad, builtin_scenario("hover"))
    assert r.verdict == "did-not-take-off" and "FAILSAFE_THR" in (r.reason or "")
    assert not r.armed.any() and r.position_m[-1, 2] == 0.0  # stays on the ground


# -- motor failure: the lost rotor's wrench, then the physics -------------------------------------
@pytest.mark.parametrize("name", ["quad_x", "hex_x"])
def test_motor_failure_initial_acceleration_and_outcome(name: str) -> None:
    af = _frame(name)
    r = simulate(_params(af), af, builtin_scenario("motor-failure"))
    k = round(3.0 * r.rate_hz)
    veh = sim_vehicle(af)
    w = r.omega_rad_s[k, 0]
    row = veh.rotors[0]
    e = row[tb.R_AXIS : tb.R_AXIS + 3]
    f = row[tb.R_KT] * w * w * e
    lost = np.cross(row[tb.R_POS : tb.R_POS + 3], f) - row[tb.R_SPIN] * row[tb.R_KQ] * w * w * e
    want = np.linalg.solve(veh.inertia_kg_m2, -lost)
    before = (r.rates_rad_s[k] - r.rates_rad_s[k - 1]) * r.rate_hz
    got = (r.rates_rad_s[k + 1] - r.rates_rad_s[k]) * r.rate_hz - before
    err = float(np.abs(got - want).max() / np.abs(want).max())
    print(f"{name} motor 0 failure: angular acceleration {got} vs J^-1 dtau {want}: {err:.1e}")
    assert err < 0.03
    assert want[0] > 0 and want[1] < 0  # front-right lost: rolls right, nose drops
    # A quad cannot hold roll, pitch and yaw on three rotors; an alternating (PNPNPN) hex X is
    # not fault tolerant either (Du, Quan, Cai 2015): both flip with the firmware's controller.
    assert r.verdict == "crashed" and r.crash_t_s is not None and r.crash_t_s > 3.0
    assert 3.0 < (r.crash_t_s or 0.0) < 4.5


# -- scenario files ---------------------------------------------------------------------------
def test_example_scenarios_fly(quad: Airframe) -> None:
    for path in sorted(SCENARIOS.glob("*.yaml")):
        sc = load_scenario(path)
        r = simulate(_params(quad), quad, sc.with_duration(min(sc.duration_s, 6.0)))
        assert r.flew, (path.name, r.reason)


def test_scenario_file_events_and_errors() -> None:
    sc = loads_scenario(
        "name: x\nduration_s: 3\nevents:\n"
        "  - {t_s: 1, gust: {velocity_m_s: [0, 4, 0], duration_s: 1}}\n"
        "  - {t_s: 0, offboard: {mode: rate, roll_rate: 0.1, throttle: 0.4}}\n"
        "  - {t_s: 0.5, motor: {output: 2, thrust: 0.5}}\n"
    )
    assert [e.kind for e in sc.events] == ["offboard", "motor", "gust"]
    assert sc.events[0].data["u"][:4] == [0.0, 0.0, 0.4, 0.1]
    bad = [
        (
            "events:\n  - {t_s: 1, gust: {velocity_m_s: [0, 4, 0], duration_s: -2}}\n",
            ":2: events[0].gust.duration_s",
        ),
        ("events:\n  - {t_s: 1, moter: {output: 1}}\n", "did you mean 'motor'"),
        ("events:\n  - {t_s: -1, arm: true}\n", "events[0].t_s"),
        ("events:\n  - {t_s: 1, set: {PID_ROLL_ANG_PP: 1}}\n", "did you mean 'PID_ROLL_ANG_P'"),
        ("duration_s: [1]\n", "duration_s"),
        ("events:\n  - {t_s: 1, offboard: {mode: 7}}\n", "passthrough, rate or angle"),
        ("events: [\n", "malformed YAML"),
    ]
    for text, part in bad:
        with pytest.raises(ScenarioError) as info:
            loads_scenario(text, "s.yaml")
        assert part in str(info.value) and "\n" not in str(info.value)
    with pytest.raises(ScenarioError, match="unknown scenario"):
        builtin_scenario("hoover")


# -- airframe fields -------------------------------------------------------------------------
def test_inertia_is_required_and_validated(quad: Airframe, tmp_path: Path) -> None:
    text = (AIRFRAMES / "quad_x.yaml").read_text(encoding="utf-8")
    without = "\n".join(line for line in text.splitlines() if not line.startswith("inertia_kg_m2"))
    p = tmp_path / "q.yaml"
    p.write_text(without, encoding="utf-8")
    with pytest.raises(SimError, match=r"q.yaml: inertia_kg_m2: missing"):
        sim_vehicle(load_airframe(p))
    for value, part in (
        ("[0.01, 0.01, -0.02]", "not positive definite"),
        ("[0.01, 0.01, 0.05]", "triangle"),
        ("[[0.01, 0.001, 0], [0, 0.01, 0], [0, 0, 0.02]]", "not symmetric"),
        ("fast", "expected 3 principal"),
    ):
        p.write_text(without + f"\ninertia_kg_m2: {value}\n", encoding="utf-8")
        with pytest.raises(AirframeError, match=part):
            load_airframe(p).checked()
    p.write_text(
        without
        + "\ninertia_kg_m2: [[0.02, 0, 0.001], [0, 0.02, 0], [0.001, 0, 0.03]]"
        + "\nmotor_time_constant_s: -1\n",
        encoding="utf-8",
    )
    with pytest.raises(AirframeError, match="motor_time_constant_s"):
        load_airframe(p).checked()
    assert quad.checked().inertia_kg_m2 == ((0.015, 0.0, 0.0), (0.0, 0.015, 0.0), (0.0, 0.0, 0.028))


# -- the command line --------------------------------------------------------------------------
@pytest.fixture(scope="module")
def quad_params(tmp_path_factory: pytest.TempPathFactory) -> Path:
    from flightmix.params import save_params

    p = tmp_path_factory.mktemp("sim") / "quad.yaml"
    save_params(_params(_frame("quad_x")), p)
    return p


def test_cli_json_trace_and_exit_codes(
    quad_params: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    trace = tmp_path / "t.csv"
    af = str(AIRFRAMES / "quad_x.yaml")
    code = main(
        ["sim", str(quad_params), "--airframe", af, "--duration", "3", "-o", str(trace), "--json"]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["verdict"] == "flew" and out["reason"] is None
    assert set(out) == {
        "scenario", "airframe", "airframe_file", "params", "verdict", "checked", "allocator",
        "reason", "criteria", "t_end_s", "crash_t_s", "final", "metrics", "warnings",
    }  # fmt: skip
    assert out["scenario"] == "hover" and out["params"] == str(quad_params) and out["checked"]
    assert {c["name"]: c["passed"] for c in out["criteria"]}["highest point"]
    assert all(set(c) == {"name", "value", "limit", "unit", "passed", "judged"}
               for c in out["criteria"])  # fmt: skip
    assert set(out["final"]) == {"position_m", "velocity_m_s", "euler_rad", "rates_rad_s"}
    lines = trace.read_text(encoding="utf-8").splitlines()
    assert lines[0].split(",") == trace_columns(4) and len(lines) == 1 + 1500
    assert (
        main(["sim", str(quad_params), "--airframe", af, "--duration", "3", "-o", str(trace)]) == 2
    )
    assert "exists" in capsys.readouterr().err
    code = main(
        ["sim", str(quad_params), "--airframe", af, "--scenario", "drop", "--duration", "3"]
    )
    text = capsys.readouterr().out
    assert code == 1 and "CRASHED: ground impact" in text
    assert main(["sim", str(quad_params), "--airframe", af, "--scenario", "nope"]) == 2
    err = capsys.readouterr().err
    assert (
        err.startswith("flightmix: error:") and "unknown scenario" in err and err.count("\n") == 1
    )


def test_cli_plot(quad_params: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out = tmp_path / "f.png"
    af = str(AIRFRAMES / "quad_x.yaml")
    assert (
        main(
            [
                "sim",
                str(quad_params),
                "--airframe",
                af,
                "--scenario",
                "motor-failure",
                "--duration",
                "4",
                "--plot",
                str(out),
            ]
        )
        == 1
    )
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- Monte-Carlo -------------------------------------------------------------------------------
def test_monte_carlo_is_reproducible(quad: Airframe) -> None:
    from flightmix.sim._montecarlo import Variation, monte_carlo

    sc = builtin_scenario("hover").with_duration(2.0)
    params = _params(quad).updated(TUNED)
    a = monte_carlo(params, quad, sc, 4, workers=1, seed=3)
    b = monte_carlo(params, quad, sc, 4, workers=2, seed=3)
    assert a == b and a.fraction == 1.0
    from flightmix.params._schema import SCHEMA

    firmware_gains = {n: s.default for n, s in SCHEMA.items() if n.startswith("PID_")}
    soft = monte_carlo(_params(quad).updated(firmware_gains), quad, sc, 4, workers=1, seed=3)
    assert soft.fraction < 1.0  # the firmware's default gains do not hold the CG offsets
    heavy = monte_carlo(
        params,
        quad,
        builtin_scenario("hover").with_duration(4.0),
        3,
        workers=1,
        variation=Variation(thrust_rel=0.0, mass_rel=0.0, wind_m_s=0.0, cg_m=0.2),
    )
    assert heavy.flown < 3  # a CG 20 cm off: the default gains cannot hold it


def test_monte_carlo_flies_the_allocator_asked_for(
    quad: Airframe, monkeypatch: pytest.MonkeyPatch
) -> None:
    """``allocator=`` is passed to every flight, and an unknown name is refused at once."""
    import flightmix.sim._montecarlo as mc_module
    from flightmix.sim._montecarlo import monte_carlo

    sc = builtin_scenario("hover").with_duration(1.0)
    params = _params(quad).updated(TUNED)
    seen: list[str] = []
    real = mc_module.simulate

    def recording(*args: object, **kwargs: object) -> object:
        seen.append(str(kwargs["allocator"]))
        return real(*args, **kwargs)  # type: ignore[arg-type]

    monkeypatch.setattr(mc_module, "simulate", recording)
    mc = monte_carlo(params, quad, sc, 3, workers=1, seed=5, allocator="optimal")
    assert mc.n == 3 and seen == ["optimal"] * 3
    assert all(o.verdict != "crashed" for o in mc.outcomes)
    with pytest.raises(FlightmixError, match="allocator"):
        monte_carlo(params, quad, sc, 2, workers=1, allocator="nonesuch")


def test_rc_lost_enters_failsafe_throttle(quad: Airframe) -> None:
    from flightmix import FlightController

    params = _params(quad)
    sc = builtin_scenario("hover")
    lost = Scenario("lost", 4.0, sc.initial, (*sc.events, *loads_scenario(
        "events:\n  - {t_s: 3, rc: {lost: true}}\n").events))  # fmt: skip
    r = simulate(params, quad, lost)
    fz = -0.3 * 0.7 * FlightController(params).max_thrust
    after = r.t_s > 3.1
    assert np.allclose(r.u[after, 2], fz, rtol=1e-6)
    assert not np.allclose(r.u[(r.t_s > 2.5) & (r.t_s < 3.0), 2], fz, rtol=1e-3)


def test_gyro_noise_and_delay_are_seen_by_the_controller(quad: Airframe) -> None:
    from flightmix.sim import SensorModel

    params = _params(quad).updated(TUNED)
    sc = builtin_scenario("hover").with_duration(3.0)
    clean = simulate(params, quad, sc)
    noisy = simulate(params, quad, sc, sensors=SensorModel(0.01, (0.0, 0.0, 0.0), 2, seed=1))
    again = simulate(params, quad, sc, sensors=SensorModel(0.01, (0.0, 0.0, 0.0), 2, seed=1))
    assert clean.flew and noisy.flew
    assert np.array_equal(noisy.u, again.u)  # seeded
    assert np.abs(noisy.u[:, 3:6]).max() > np.abs(clean.u[:, 3:6]).max()
