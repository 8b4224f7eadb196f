"""Fixed-wing aerodynamics (rosflight_sim's Beard & McLain model) and advance-ratio propellers."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from flightmix.design import Airframe, AirframeError, design_mixer
from flightmix.design._maths import GRAVITY
from flightmix.formats._flightmix_file import load_airframe, loads_airframe
from flightmix.model import _actuator_tables as tb
from flightmix.model._vehicle import Vehicle
from flightmix.sim import _physics as ph
from flightmix.sim import builtin_scenario, kernel_params, sim_vehicle, simulate
from flightmix.sim._scenario import Event, InitialState, Scenario

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
EXAMPLE = AIRFRAMES / "fixedwing_sim.yaml"


@pytest.fixture(scope="module")
def plane() -> Airframe:
    return load_airframe(EXAMPLE).checked()


def _derivative(
    veh: Vehicle, x: np.ndarray, cmd: np.ndarray | None = None, health: float = 1.0
) -> np.ndarray:
    n, m = veh.n_rotors, veh.n_surfaces
    dx = np.zeros_like(x)
    cmd = np.zeros(max(n, 1)) if cmd is None else cmd
    scmd = np.array([x[ph.X_OMEGA + n + j] for j in range(m)]) if m else np.zeros(1)
    ph._derivative(
        x, cmd, scmd, veh.battery_v, veh.rotors, veh.surfaces, kernel_params(veh),
        np.ascontiguousarray(veh.inertia_kg_m2), np.linalg.inv(veh.inertia_kg_m2),
        np.full(max(n, 1), health), dx, np.zeros(max(n, 1)),
    )  # fmt: skip
    return dx


def _gliding(veh: Vehicle, speed: float, alpha: float) -> np.ndarray:
    """Level attitude (body = NED) at ``speed`` with angle of attack ``alpha``, 100 m up."""
    x = np.zeros(ph.X_OMEGA + veh.n_rotors + veh.n_surfaces)
    x[2] = -100.0
    x[3] = speed * math.cos(alpha)
    x[5] = speed * math.sin(alpha)
    x[6] = 1.0
    return x


def test_example_loads_and_round_trips(plane: Airframe) -> None:
    assert plane.aero is not None and len(plane.aero.controls) == 3
    assert plane.propeller.ct_poly is not None and plane.propeller.cq_poly is not None
    assert plane.propeller.ct == plane.propeller.ct_poly[0]  # ct defaults to CT_0
    back = Airframe.from_dict(plane.to_dict(), source=plane.source)
    assert back == plane
    assert back.checked() == plane
    assert "aero" in plane.to_dict() and "ct_poly" in plane.to_dict()["propeller"]
    # an airframe without the new fields leaves them out
    plain = load_airframe(AIRFRAMES / "fixedwing_aetr.yaml")
    assert "aero" not in plain.to_dict() and "ct_poly" not in plain.to_dict()["propeller"]


@pytest.mark.parametrize(("speed", "alpha_deg"), [(15.0, 0.0), (20.0, 4.0), (12.0, -3.0)])
def test_lift_drag_and_pitching_moment_closed_form(
    plane: Airframe, speed: float, alpha_deg: float
) -> None:
    veh = sim_vehicle(plane)
    w = plane.aero
    assert w is not None
    alpha = math.radians(alpha_deg)
    # health 0: the (windmilling) propeller gives nothing, only the airframe's aerodynamics act
    dx = _derivative(veh, _gliding(veh, speed, alpha), health=0.0)
    fx = plane.mass_kg * dx[3]
    fz = plane.mass_kg * (dx[5] - GRAVITY)
    lift = fx * math.sin(alpha) - fz * math.cos(alpha)
    drag = -(fx * math.cos(alpha) + fz * math.sin(alpha))
    qbar_s = 0.5 * plane.air_density * speed**2 * w.wing_area_m2
    cl = w.cl_0 + w.cl_alpha * alpha
    aspect = w.wing_span_m**2 / w.wing_area_m2
    cd = w.cd_p + cl**2 / (math.pi * w.oswald_efficiency * aspect)
    assert lift == pytest.approx(qbar_s * cl, rel=1e-12)
    assert drag == pytest.approx(qbar_s * cd, rel=1e-12)
    torque = veh.inertia_kg_m2 @ dx[10:13]  # at zero rates: J dw/dt = M
    m_want = qbar_s * w.wing_chord_m * (w.cm_0 + w.cm_alpha * alpha)
    assert torque[1] == pytest.approx(m_want, rel=1e-12)
    assert abs(torque[0]) < 1e-9 and abs(torque[2]) < 1e-9
    assert abs(dx[4]) < 1e-12  # no sideslip, no side force


def test_no_aerodynamics_below_two_metres_per_second(plane: Airframe) -> None:
    veh = sim_vehicle(plane)
    dx = _derivative(veh, _gliding(veh, 1.9, 0.1), health=0.0)
    assert dx[3] == 0.0 and dx[5] == GRAVITY and not dx[10:13].any()


def test_each_control_gives_its_surface_torque_per_unit(plane: Airframe) -> None:
    """The example's torque_per_unit (what the mixer is designed with) is what full deflection
    gives at 15 m/s through the aero block, sign and size (to the 4 digits written)."""
    veh = sim_vehicle(plane)
    base = _gliding(veh, 15.0, 0.0)
    ref = veh.inertia_kg_m2 @ _derivative(veh, base, health=0.0)[10:13]
    for j, s in enumerate(plane.surfaces):
        x = base.copy()
        x[ph.X_OMEGA + veh.n_rotors + j] = 1.0
        got = veh.inertia_kg_m2 @ _derivative(veh, x, health=0.0)[10:13] - ref
        k = int(np.argmax(np.abs(s.torque_per_unit)))
        assert got[k] == pytest.approx(s.torque_per_unit[k], rel=1e-3), s.name
        # the surface's own torque_per_unit is not added on top (it acts through the model)
        assert np.all(veh.surfaces[j, tb.S_TORQUE : tb.S_TORQUE + 3] == 0.0)


def test_hover_only_warning_only_without_aero_block(plane: Airframe) -> None:
    plain = load_airframe(AIRFRAMES / "fixedwing_aetr.yaml")
    for af, warned in ((plain, True), (plane, False)):
        params = design_mixer(af).params.updated({"FAILSAFE_THR": 0.3})
        res = simulate(params, af, dataclasses.replace(builtin_scenario("drop"), duration_s=0.5))
        assert any("hover physics only" in w for w in res.warnings) is warned


def _trimmed_glide(af: Airframe) -> tuple[float, float, float]:
    """Closed-form steady glide with the controls neutral: ``C_m = 0`` gives alpha, the aero
    force balances the weight (speed), ``tan(gamma) = C_D / C_L`` (descent angle)."""
    w = af.aero
    assert w is not None
    alpha = -w.cm_0 / w.cm_alpha
    cl = w.cl_0 + w.cl_alpha * alpha
    cd = w.cd_p + cl**2 / (math.pi * w.oswald_efficiency * w.wing_span_m**2 / w.wing_area_m2)
    speed = math.sqrt(
        2.0 * af.mass_kg * GRAVITY / (af.air_density * w.wing_area_m2 * math.hypot(cl, cd))
    )
    return alpha, speed, math.atan2(cd, cl)


def test_trimmed_glide_holds_for_four_seconds(plane: Airframe) -> None:
    """Started in the closed-form trimmed glide (propeller stopped, disarmed, servos neutral),
    the simulated aircraft stays in it: speed, descent angle and attitude hold."""
    alpha, speed, gamma = _trimmed_glide(plane)
    params = design_mixer(plane).params.updated({"FAILSAFE_THR": 0.3})
    ini = InitialState(
        position_m=(0.0, 0.0, -200.0),
        velocity_m_s=(speed * math.cos(gamma), 0.0, speed * math.sin(gamma)),
        euler_rad=(0.0, alpha - gamma, 0.0),
    )
    stop = Event(0.0, "motor", {"output": 4, "thrust": 0.0})  # no windmilling drag
    res = simulate(params, plane, Scenario("glide", 4.0, ini, (stop,)))
    assert res.flew, res.reason
    v = res.velocity_m_s
    got_speed = np.linalg.norm(v, axis=1)
    got_gamma = np.arctan2(v[:, 2], np.hypot(v[:, 0], v[:, 1]))
    print(
        f"trimmed glide: alpha {math.degrees(alpha):.2f} deg, {speed:.3f} m/s, descent "
        f"{math.degrees(gamma):.3f} deg; simulated over 4 s: speed {got_speed.min():.3f}.."
        f"{got_speed.max():.3f} m/s, descent {np.degrees(got_gamma.min()):.3f}.."
        f"{np.degrees(got_gamma.max()):.3f} deg, max |roll| "
        f"{np.degrees(np.abs(res.euler_rad[:, 0]).max()):.2e} deg"
    )
    assert np.all(np.abs(got_speed - speed) < 1e-3 * speed)
    assert np.all(np.abs(got_gamma - gamma) < math.radians(0.05))
    assert np.all(np.abs(res.euler_rad[:, 1] - (alpha - gamma)) < math.radians(0.05))
    assert np.abs(res.euler_rad[:, 0]).max() < 1e-6


def test_off_trim_release_settles_into_a_stable_glide(plane: Airframe) -> None:
    """Released level at 18 m/s (far from the 13 m/s trim) the aircraft, statically stable
    (cm_alpha < 0), does not crash or diverge: a phugoid about the glide."""
    params = design_mixer(plane).params.updated({"FAILSAFE_THR": 0.3})
    ini = InitialState(position_m=(0.0, 0.0, -200.0), velocity_m_s=(18.0, 0.0, 0.0))
    stop = Event(0.0, "motor", {"output": 4, "thrust": 0.0})
    res = simulate(params, plane, Scenario("release", 6.0, ini, (stop,)))
    assert res.flew, res.reason
    speed = np.linalg.norm(res.velocity_m_s, axis=1)
    assert speed.min() > 6.0 and speed.max() <= 18.0 + 1e-9
    assert np.abs(res.euler_rad[:, 0]).max() < 1e-6  # no lateral excitation


# -- advance-ratio propellers ------------------------------------------------------------------
def _with_poly(af: Airframe, ct1: float, ct2: float, cq1: float, cq2: float) -> Airframe:
    p = af.propeller
    prop = dataclasses.replace(p, ct_poly=(p.ct, ct1, ct2), cq_poly=(p.cq, cq1, cq2))
    return dataclasses.replace(af, propeller=prop).checked()


def test_polynomial_constant_term_gives_constant_ct_thrust_at_zero_airspeed() -> None:
    quad = dataclasses.replace(
        load_airframe(AIRFRAMES / "quad_x.yaml"), motor_time_constant_s=0.0
    ).checked()
    poly = _with_poly(quad, -0.11, -0.13, 0.0015, -0.014)
    v_const, v_poly = sim_vehicle(quad), sim_vehicle(poly)
    assert kernel_params(v_const)[ph.P_POLY] == 0.0 and kernel_params(v_poly)[ph.P_POLY] == 1.0
    cmd = np.full(4, 0.55)
    x = np.zeros(ph.X_OMEGA + 4)
    x[2] = -10.0
    x[6] = 1.0
    a_const = _derivative(v_const, x, cmd)
    a_poly = _derivative(v_poly, x, cmd)
    assert a_const[5] < -1.0  # a real thrust
    assert a_poly[5] == pytest.approx(a_const[5], rel=1e-12)
    assert np.allclose(a_poly[10:13], a_const[10:13], rtol=1e-12, atol=1e-15)
    # climbing at 3 m/s: the axial inflow lowers thrust (CT_1, CT_2 < 0)
    x[5] = -3.0
    assert _derivative(v_poly, x, cmd)[5] > _derivative(v_const, x, cmd)[5]


def test_polynomial_thrust_matches_rosflight_formula(plane: Airframe) -> None:
    """Full throttle at 15 m/s straight ahead: the thrust is
    rho D^4 CT_0 W^2 / (4 pi^2) + rho D^3 CT_1 V W / (2 pi) + rho D^2 CT_2 V^2 at the speed W
    that balances the motor against C_Q(J) (rosflight_sim section 3.5)."""
    veh = sim_vehicle(plane)
    prop, motor, rho = plane.propeller, plane.motor, plane.air_density
    assert prop.ct_poly is not None and prop.cq_poly is not None
    d, kq = prop.diameter_m, motor.kv_v_s_per_rad
    r, i0 = motor.resistance_ohm, motor.no_load_current_a
    v, volts = 15.0, plane.battery_max_v
    a = prop.cq_poly[0] * rho * d**5 / (2 * math.pi) ** 2
    b = prop.cq_poly[1] * rho * d**4 * v / (2 * math.pi) + kq**2 / r
    c = prop.cq_poly[2] * rho * d**3 * v**2 - kq / r * volts + kq * i0
    w = (-b + math.sqrt(b * b - 4 * a * c)) / (2 * a)
    thrust = (rho * d**4 * prop.ct_poly[0] * w**2 / (4 * math.pi**2)
              + rho * d**3 * prop.ct_poly[1] * v * w / (2 * math.pi)
              + rho * d**2 * prop.ct_poly[2] * v**2)  # fmt: skip
    x = _gliding(veh, v, 0.0)
    with_prop = _derivative(veh, x, np.ones(1))
    without = _derivative(veh, x, np.ones(1), health=0.0)
    got = plane.mass_kg * (with_prop[3] - without[3])
    print(f"prop thrust at 15 m/s, full throttle: {got:.3f} N (formula {thrust:.3f} N)")
    assert got == pytest.approx(thrust, rel=1e-9)


# -- file errors -------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("cl_alpha: 5.61", "cl_alpha: .nan", r"aero\.cl_alpha: expected a finite number"),
        ("cm_q: -38.21", "cm_q: steep", r"aero\.cm_q: expected a number"),
        ("wing_span_m: 2.08", "wing_span_m: 0", r"aero\.wing_span_m: expected a positive"),
        ("cn_r: -0.1541", "cn_rr: -0.1541", r"aero\.cn_rr: unknown field.*'cn_r'"),
        ("surface: rudder,", "surface: fin,", r"aero\.controls\[2\]\.surface: no surface .*'fin'"),
        ("[0.0, 0.0, -0.6981317]}", "[0.0, 0.0]}", r"aero\.controls\[2\]\.rad_per_unit: expected"),
        ("-0.011779]", ".inf]", r"propeller\.cq_poly\[2\]: expected a finite number"),
    ],
)  # fmt: skip
def test_bad_aero_fields_are_one_line_errors(old: str, new: str, message: str) -> None:
    text = EXAMPLE.read_text()
    assert old in text
    with pytest.raises(AirframeError, match=r"^fw\.yaml:\d+: " + message) as err:
        loads_airframe(text.replace(old, new, 1), "fw.yaml").checked()
    assert "\n" not in str(err.value)
