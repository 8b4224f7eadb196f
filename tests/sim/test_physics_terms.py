"""rosflight_sim's multirotor terms in flightmix's physics: induced drag, ground effect, the
coefficient floor and gravity, against their formulas on the shipped rosflight_sim vehicle.

The vehicle is rosflight_sim's ``multirotor_dynamics.yaml`` (tests/data), converted with the
converter; every coefficient a test uses is read from that file, none typed in.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightmix.design import Airframe
from flightmix.errors import AirframeError
from flightmix.formats import _rosflight_sim as rs
from flightmix.formats._flightmix_file import dumps_airframe, loads_airframe
from flightmix.model import _actuator_tables as tb
from flightmix.model._constants import GRAVITY
from flightmix.model._vehicle import Vehicle
from flightmix.sim import _physics as ph
from flightmix.sim._vehicle import kernel_params, sim_vehicle

DATA = Path(__file__).resolve().parents[1] / "data" / "rosflight_sim_multirotor_dynamics.yaml"


def _file_params() -> dict[str, Any]:
    """Every parameter of the shipped file, node blocks merged."""
    root = yaml.safe_load(DATA.read_text())
    out: dict[str, Any] = {}
    for block in root.values():
        out.update(block["ros__parameters"])
    return out


@pytest.fixture(scope="module")
def shipped() -> Airframe:
    return rs.read(DATA.read_text(), str(DATA), "rosflight_sim").airframe.checked()


@pytest.fixture(scope="module")
def params() -> dict[str, Any]:
    return _file_params()


def _state(
    altitude_m: float = 20.0,
    velocity_ned: tuple[float, float, float] = (0.0, 0.0, 0.0),
    roll_rad: float = 0.0,
) -> np.ndarray:
    """At rest (or moving at ``velocity_ned``) ``altitude_m`` up, rolled by ``roll_rad``."""
    x = np.zeros(13 + 4)
    x[2] = -altitude_m
    x[3:6] = velocity_ned
    x[6:10] = (math.cos(roll_rad / 2), math.sin(roll_rad / 2), 0.0, 0.0)
    return x


def _step(
    veh: Vehicle,
    x: np.ndarray,
    cmd: float,
    dt: float = 1e-6,
    wind: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> tuple[np.ndarray, np.ndarray]:
    """One RK4 step of ``dt`` s at motor command ``cmd``: (new state, mean acceleration)."""
    x1 = x.copy()
    st = np.zeros(ph.N_STATUS)
    j = np.ascontiguousarray(veh.inertia_kg_m2)
    ph.integrate(
        x1, st, np.full(veh.n_rotors, cmd), np.zeros(1), veh.rotors, veh.surfaces,
        kernel_params(veh, wind), j, np.linalg.inv(j), np.ones(veh.n_rotors), 1, dt,
    )  # fmt: skip
    return x1, (x1[3:6] - x[3:6]) / dt


def _without(af: Airframe, **fields: Any) -> Vehicle:
    return sim_vehicle(dataclasses.replace(af, **fields))


# -- reading: the converter sets every term -------------------------------------------------
def test_converted_airframe_has_rosflight_sims_terms(shipped: Airframe, params: dict) -> None:
    assert shipped.induced_drag_s_per_m == params["CD_induced"]
    assert shipped.ground_effect_n == tuple(params["ground_effect"])
    assert shipped.propeller_coefficient_floor == rs.SIM_COEFFICIENT_FLOOR
    assert shipped.gravity_m_s2 == rs.ROSFLIGHT_SIM_GRAVITY != GRAVITY  # the file sets none: 9.81
    veh = sim_vehicle(shipped)
    par = kernel_params(veh)
    assert par[ph.P_G] == rs.ROSFLIGHT_SIM_GRAVITY
    assert par[ph.P_CD_INDUCED] == params["CD_induced"]
    assert list(par[ph.P_GE : ph.P_GE + 5]) == list(params["ground_effect"])


def test_defaults_keep_todays_physics() -> None:
    af = loads_airframe(
        "mass_kg: 1.0\nbattery_max_v: 12.0\ninertia_kg_m2: [0.01, 0.01, 0.02]\n"
        "propeller: {diameter_m: 0.2, ct: 0.1, cq: 0.005}\n"
        "motor: {resistance_ohm: 0.1, kv_rpm_per_v: 900, no_load_current_a: 0.5}\n"
        "rotors:\n  - {output: 0, position_m: [0, 0, 0], spin: CCW}\n",
        "one.yaml",
    ).checked()
    assert af.gravity_m_s2 == GRAVITY
    assert af.induced_drag_s_per_m == 0.0 and af.ground_effect_n is None
    assert af.propeller_coefficient_floor == 0.0
    veh = sim_vehicle(af)
    par = kernel_params(veh)
    assert par[ph.P_G] == GRAVITY and par[ph.P_CD_INDUCED] == 0.0
    assert not par[ph.P_GE : ph.P_GE + 5].any()
    assert not veh.rotors[:, tb.R_KT_FLOOR].any() and not veh.rotors[:, tb.R_KQ_FLOOR].any()


# -- ground effect ---------------------------------------------------------------------------
def test_ground_effect_is_the_polynomial_at_half_a_metre(shipped: Airframe, params: dict) -> None:
    """The issue's +3.3 N at 0.5 m, from the file's polynomial, acting with the motors stopped
    (rosflight_sim's term does not depend on thrust)."""
    g = params["ground_effect"]
    want = max(0.0, float(np.polyval(g, 0.5)))
    assert round(want, 1) == 3.3
    veh = sim_vehicle(shipped)
    assert ph.ground_effect_force(kernel_params(veh), 0.5) == pytest.approx(want, rel=1e-12)
    _, acc = _step(veh, _state(0.5), 0.0)
    _, acc_free = _step(_without(shipped, ground_effect_n=None), _state(0.5), 0.0)
    print(f"ground effect at 0.5 m: {want:.4f} N; az {acc[2]:.6f} vs {acc_free[2]:.6f} m/s^2")
    assert acc_free[2] == pytest.approx(shipped.gravity_m_s2, rel=1e-9)
    assert acc[2] == pytest.approx(shipped.gravity_m_s2 - want / shipped.mass_kg, rel=1e-6)
    # the same push at a hover command: it does not scale with the thrust
    _, acc_on = _step(veh, _state(0.5), 0.48)
    _, acc_on_free = _step(_without(shipped, ground_effect_n=None), _state(0.5), 0.48)
    assert acc_on_free[2] - acc_on[2] == pytest.approx(want / shipped.mass_kg, rel=1e-6)


def test_ground_effect_is_zero_where_the_polynomial_is_negative(
    shipped: Airframe, params: dict
) -> None:
    veh = sim_vehicle(shipped)
    for h in (0.0, 0.05, 2.0, 10.0):
        assert np.polyval(params["ground_effect"], h) < 0.0
        assert ph.ground_effect_force(kernel_params(veh), h) == 0.0
        if h > 0.0:
            _, acc = _step(veh, _state(h), 0.0)
            assert acc[2] == pytest.approx(shipped.gravity_m_s2, rel=1e-9)


def test_ground_effect_pushes_along_body_z(shipped: Airframe, params: dict) -> None:
    """Body axes, as rosflight_sim: rolled 30 degrees right, the push leans right (+y NED)."""
    roll = math.radians(30.0)
    f = float(np.polyval(params["ground_effect"], 0.5))
    _, acc = _step(sim_vehicle(shipped), _state(0.5, roll_rad=roll), 0.0)
    assert acc[1] == pytest.approx(f * math.sin(roll) / shipped.mass_kg, rel=1e-6)
    assert acc[2] == pytest.approx(
        shipped.gravity_m_s2 - f * math.cos(roll) / shipped.mass_kg, rel=1e-6
    )


# -- induced drag ----------------------------------------------------------------------------
def _hover_command(veh: Vehicle, weight_n: float) -> float:
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        x1, _ = _step(veh, _state(), mid)
        thrust = sum(ph.rotor_load(veh.rotors, i, x1[13 + i])[0] for i in range(veh.n_rotors))
        lo, hi = (mid, hi) if thrust < weight_n else (lo, mid)
    return 0.5 * (lo + hi)


def test_induced_drag_at_5_m_s_forward(shipped: Airframe, params: dict) -> None:
    """``-CD_induced T u_r`` on top of the body drag: at hover thrust and 5 m/s forward the
    horizontal drag is 7.8 times the body drag alone (the issue's number)."""
    veh = sim_vehicle(shipped)
    plain = _without(shipped, induced_drag_s_per_m=0.0)
    weight = shipped.mass_kg * shipped.gravity_m_s2
    cmd = _hover_command(veh, weight)
    x = _state(velocity_ned=(5.0, 0.0, 0.0))
    x1, acc = _step(veh, x, cmd)
    _, acc_plain = _step(plain, x, cmd)
    thrust = sum(ph.rotor_load(veh.rotors, i, x1[13 + i])[0] for i in range(4))
    assert thrust == pytest.approx(weight, rel=1e-6)
    induced = -params["CD_induced"] * thrust * 5.0
    assert (acc[0] - acc_plain[0]) * shipped.mass_kg == pytest.approx(induced, rel=1e-6)
    body = -0.5 * params["rho"] * params["CD"] * params["A_c"] * 5.0**2
    assert acc_plain[0] * shipped.mass_kg == pytest.approx(body, rel=1e-6)
    ratio = acc[0] / acc_plain[0]
    print(f"induced {induced:.3f} N + body {body:.3f} N at 5 m/s: x{ratio:.2f} the body drag")
    assert round(ratio, 1) == 7.8
    assert acc[1] == pytest.approx(0.0, abs=1e-9)


def test_induced_drag_uses_body_axis_airspeed(shipped: Airframe, params: dict) -> None:
    """Rolled by phi and moving right at V (NED), the body airspeed is ``v_r = V cos(phi)``
    (``w_r`` takes no part), so the NED side force is ``-k T V cos^2(phi)``, not ``-k T V``;
    and in a wind it is the air-relative speed that counts."""
    k = params["CD_induced"]
    roll, speed = math.radians(40.0), 4.0
    veh = sim_vehicle(shipped)
    plain = _without(shipped, induced_drag_s_per_m=0.0)
    x = _state(velocity_ned=(0.0, speed, 0.0), roll_rad=roll)
    x1, acc = _step(veh, x, 0.5)
    _, acc_plain = _step(plain, x, 0.5)
    # the inflow along the tilted axis: the climb component of the airspeed
    v_in = max(0.0, speed * math.sin(roll))
    thrust = sum(ph.rotor_load(veh.rotors, i, x1[13 + i], v_in)[0] for i in range(4))
    want_y = -k * thrust * speed * math.cos(roll) ** 2
    # body y leans down to the right when rolled right: the push along -y lifts a little
    want_z = -k * thrust * speed * math.cos(roll) * math.sin(roll)
    got = (acc - acc_plain) * shipped.mass_kg
    assert got[1] == pytest.approx(want_y, rel=1e-6)
    assert got[2] == pytest.approx(want_z, rel=1e-6)
    # still air vs a wind: at rest in a 5 m/s wind from the north the rotors are pushed south
    x = _state()
    x1, acc = _step(veh, x, 0.5, wind=(-5.0, 0.0, 0.0))
    _, acc_plain = _step(plain, x, 0.5, wind=(-5.0, 0.0, 0.0))
    thrust = sum(ph.rotor_load(veh.rotors, i, x1[13 + i])[0] for i in range(4))
    assert (acc[0] - acc_plain[0]) * shipped.mass_kg == pytest.approx(-k * thrust * 5.0, rel=1e-6)


# -- the coefficient floor -------------------------------------------------------------------
def test_coefficient_floor_at_idle_in_a_climb(shipped: Airframe, params: dict) -> None:
    """At idle (command 0.1) climbing at 5 m/s, C_T(J) < 0: extrapolated, the rotors pull down
    (-2.7 N in all, the issue's number); rosflight_sim's floor gives 1e-4 instead."""
    x = _state(velocity_ned=(0.0, 0.0, -5.0))
    d, rho = params["D_prop"], params["rho"]
    for floor in (0.0, rs.SIM_COEFFICIENT_FLOOR):
        veh = _without(shipped, propeller_coefficient_floor=floor)
        x1, _ = _step(veh, x, 0.1)
        total_t = 0.0
        for i in range(4):
            w = x1[13 + i]
            j = 2.0 * math.pi * 5.0 / (w * d)
            ct = params["CT_0"] + params["CT_1"] * j + params["CT_2"] * j * j
            cq = params["CQ_0"] + params["CQ_1"] * j + params["CQ_2"] * j * j
            assert ct < 0.0
            if floor:
                ct = floor
                cq = cq if cq > 0.0 else floor
            t, q = ph.rotor_load(veh.rotors, i, w, 5.0)
            assert t == pytest.approx(ct * rho * d**4 * w * w / (4 * math.pi**2), rel=1e-9)
            spin = veh.rotors[i, tb.R_SPIN]
            assert q == pytest.approx(-spin * cq * rho * d**5 * w * w / (4 * math.pi**2), rel=1e-9)
            total_t += t
        print(f"floor {floor:g}: idle thrust in a 5 m/s climb {total_t:.4f} N")
        if floor:
            assert 0.0 < total_t < 1e-2
        else:
            assert round(total_t, 1) == -2.7


def test_coefficient_floor_also_clamps_the_torque(shipped: Airframe, params: dict) -> None:
    """Far enough up the advance ratio C_Q(J) turns negative too; the floor replaces it."""
    veh = sim_vehicle(shipped)
    d, rho = params["D_prop"], params["rho"]
    w, v = 50.0, 8.0
    j = 2.0 * math.pi * v / (w * d)
    assert params["CQ_0"] + params["CQ_1"] * j + params["CQ_2"] * j * j < 0.0
    _, q = ph.rotor_load(veh.rotors, 0, w, v)
    floor_q = rs.SIM_COEFFICIENT_FLOOR * rho * d**5 * w * w / (4 * math.pi**2)
    assert abs(q) == pytest.approx(floor_q, rel=1e-9)
    _, q_free = ph.rotor_load(_without(shipped, propeller_coefficient_floor=0.0).rotors, 0, w, v)
    assert q_free * q < 0.0  # extrapolated, the drag torque reverses


# -- gravity ---------------------------------------------------------------------------------
@pytest.mark.parametrize("g", [GRAVITY, 9.81, 3.72])
def test_gravity_is_the_airframes(shipped: Airframe, g: float) -> None:
    veh = _without(shipped, gravity_m_s2=g, ground_effect_n=None)
    _, acc = _step(veh, _state(), 0.0)
    assert acc[2] == pytest.approx(g, rel=1e-12)


# -- airframe files --------------------------------------------------------------------------
def test_airframe_file_round_trips_the_terms(shipped: Airframe) -> None:
    text = dumps_airframe(shipped)
    back = loads_airframe(text, "back.yaml").checked()
    for name in (
        "gravity_m_s2", "induced_drag_s_per_m", "ground_effect_n", "propeller_coefficient_floor"
    ):  # fmt: skip
        assert getattr(back, name) == getattr(shipped, name), name


@pytest.mark.parametrize(
    ("line", "field", "message"),
    [
        ("gravity_m_s2: 0", "gravity_m_s2", "expected a positive number"),
        ("induced_drag_s_per_m: -0.05", "induced_drag_s_per_m", "expected a number >= 0"),
        ("propeller_coefficient_floor: -1.0e-4", "propeller_coefficient_floor", ">= 0"),
        ("ground_effect_n: [1, 2, 3]", "ground_effect_n", "expected 5 numbers"),
        ("ground_effect_n: [1, 2, x, 4, 5]", "ground_effect_n[2]", "expected a number"),
    ],
)
def test_bad_terms_are_one_line_errors(line: str, field: str, message: str) -> None:
    text = (
        "mass_kg: 1.0\nbattery_max_v: 12.0\n"
        "propeller: {diameter_m: 0.2, ct: 0.1, cq: 0.005}\n"
        "motor: {resistance_ohm: 0.1, kv_rpm_per_v: 900, no_load_current_a: 0.5}\n"
        "rotors:\n  - {output: 0, position_m: [0, 0, 0], spin: CCW}\n" + line + "\n"
    )
    with pytest.raises(AirframeError) as err:
        loads_airframe(text, "bad.yaml").checked()
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(f"bad.yaml:7: {field}:") and message in msg, msg


def test_ground_effect_that_grows_away_from_the_ground_is_warned(shipped: Airframe) -> None:
    """The shipped polynomial vanishes away from the ground: no remark. Its sign flipped (a
    slip that makes it grow with height as h^4) is named, with the force far up."""
    assert not any("ground_effect_n" in w for w in shipped.warnings)
    flipped = tuple(-g for g in shipped.ground_effect_n or ())
    af = dataclasses.replace(shipped, ground_effect_n=flipped, warnings=()).checked()
    remarks = [w for w in af.warnings if "ground_effect_n" in w]
    assert len(remarks) == 1 and "N at 100 m up" in remarks[0], af.warnings


# -- the Python and the compiled kernels agree -----------------------------------------------
_SCRIPT = """
import json, math, sys
import numpy as np
from flightmix.formats import _rosflight_sim as rs
from flightmix.sim import _physics as ph
from flightmix.sim._vehicle import kernel_params, sim_vehicle
af = rs.read(open(sys.argv[1]).read(), "f", "f").airframe.checked()
veh = sim_vehicle(af)
x = np.zeros(17); x[2] = -0.4; x[3:6] = (3.0, -1.0, -4.0)
x[6:10] = (math.cos(0.1), math.sin(0.1), 0.0, 0.0); x[10:13] = (0.3, -0.2, 0.1)
st = np.zeros(ph.N_STATUS)
j = np.ascontiguousarray(veh.inertia_kg_m2)
ph.integrate(x, st, np.array([0.1, 0.3, 0.5, 0.7]), np.zeros(1), veh.rotors, veh.surfaces,
             kernel_params(veh, (1.0, 2.0, 0.0)), j, np.linalg.inv(j), np.ones(4), 200, 1e-3)
print(json.dumps([float(v) for v in x]))
"""


def _run(no_jit: bool) -> list[float]:
    env = dict(os.environ)
    env.pop("FLIGHTMIX_NO_JIT", None)
    if no_jit:
        env["FLIGHTMIX_NO_JIT"] = "1"
    out = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(DATA)], env=env, capture_output=True, text=True,
        check=True, timeout=120,
    )  # fmt: skip
    result: list[float] = json.loads(out.stdout)
    return result


@pytest.mark.skipif(ph._njit is None, reason="numba not installed: one path only")
def test_python_and_compiled_physics_agree() -> None:
    """0.2 s with every term active (idle rotors in a climb at the floor, induced drag in a wind,
    ground effect at 0.4 m): the plain-Python kernel and the compiled one give the same state."""
    py = np.array(_run(True))
    jit = np.array(_run(False))
    print(f"Python vs compiled: largest difference {np.abs(py - jit).max():.2e}")
    assert np.allclose(py, jit, rtol=1e-12, atol=1e-12)
