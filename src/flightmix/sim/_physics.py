"""The vehicle's physics step, compiled with numba: rotors, servos, drag, gravity, ground, RK4.

Everything is on plain float64 arrays built by :mod:`flightmix.sim._vehicle`; :func:`integrate`
advances the rigid body over one control period in ``n_sub`` classical RK4 steps, holding the
mixer outputs (zero-order hold, as the ESCs and servos see them). One control period of the
closed loop (the firmware's mix, the pulses, the trace, the crash rules) is
:mod:`flightmix.sim._cycle`.

State vector ``x`` (float64, ``13 + n_rotors + n_surfaces``):

- ``x[0:3]`` position, NED, m (``z = -altitude``; the ground is ``z = 0``);
- ``x[3:6]`` velocity, NED (inertial axes), m/s;
- ``x[6:10]`` attitude quaternion ``(w, x, y, z)``, Hamilton, body -> NED;
- ``x[10:13]`` body rates ``p, q, r``, rad/s;
- ``x[13:13+n]`` rotor speeds Omega, rad/s (one per rotor, airframe order);
- then one servo deflection per surface, in units of full deflection (-1..1).

Status vector ``st`` (float64, :data:`N_STATUS`): landed flag, largest ground impact speed
(m/s), battery terminal voltage (V), battery current (A).

Rotor model (``docs/firmware/mixer.md`` section 10 and rosflight_sim section 2.2): the
motor command ``c`` (the raw output, 0..1) gives ``V_in = c V_batt``; the steady rotor speed is
the positive root of the one motor equation ``a Omega^2 + b Omega + c0 = V_in`` whose
coefficients come from :func:`flightmix.design.motor_coefficients` (the equation the mixer
inverts), 0 at or below ``c0 = R i0``; with a motor time constant ``tau`` the speed follows it
as ``dOmega/dt = (Omega_ss - Omega) / tau``, else instantly. Thrust ``kT Omega^2`` along the
rotor's axis and drag torque ``-s kQ Omega^2`` along it (``s`` = +1 CCW seen from above), plus
``r x F``; both scaled by the rotor's health (faults). The battery sags as
``V = V_oc - R_b I``, ``I = sum c_i (c_i V - K_V Omega_i) / R_i`` (solved for ``V`` with the
rotor speeds of the previous step).

rosflight_sim's multirotor terms (its section 2.4; zero unless the airframe gives them, see
``docs/airframe-format.md``): the rotor induced drag ``-k T (u_r, v_r, 0)`` in body axes
(``P_CD_INDUCED``, ``T`` the total thrust, ``u_r, v_r`` the body-axis airspeed); the ground
effect ``max(0, g0 h^4 + ... + g4)`` N along body ``-z`` at altitude ``h``, whatever the thrust
(``P_GE``); the floor of the advance-ratio coefficients (``R_KT_FLOOR``, ``R_KQ_FLOOR``: a
``C_T(J)`` or ``C_Q(J)`` at or below 0 becomes the floor); gravity ``P_G``. In closed loop the
motors and servos are driven by the board's whole-microsecond pulse widths
(:func:`flightmix.sim._cycle.pulse_drive`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from flightmix.jit import njit as _njit

# The columns of the rotor and surface tables, defined with the vehicle (flightmix.model).
from flightmix.model._actuator_tables import (
    R_A,
    R_AXIS,
    R_B,
    R_B1,
    R_C,
    R_C2,
    R_KQ,
    R_KQ1,
    R_KQ2,
    R_KQ_FLOOR,
    R_KT,
    R_KT1,
    R_KT2,
    R_KT_FLOOR,
    R_POS,
    R_RES,
    R_SPIN,
    R_TAU,
    S_DEFL,
    S_FORCE,
    S_TORQUE,
)

# Entries of the parameter vector.
P_MASS = 0
P_G = 1
P_RHO = 2
P_BATT_V = 3  # open-circuit battery voltage, V
P_BATT_R = 4  # internal resistance, ohm
P_CDA = 5  # body drag area, m^2
P_SERVO_TAU = 6
P_SERVO_RATE = 7
P_WIND = 8  # 8..10 wind, NED, m/s
P_ALLOW_TILT = 11  # 1: tilting past 90 degrees is not a crash
P_BOX = 12  # 12..14 centre of the flight box, NED, m
P_BOX_HALF = 15  # half-width of the box, m
P_IMPACT = 16  # a ground impact faster than this (m/s) is a crash
P_POLY = 17  # 1: some rotor has advance-ratio polynomials
P_AERO = 18  # 1: fixed-wing aerodynamics (then the entries below)
P_AERO_S = 19  # wing area, m^2
P_AERO_B = 20  # span, m
P_AERO_C = 21  # mean chord, m
P_AERO_PI_E_AR = 22  # pi e AR (induced drag)
P_AERO_COEF = 23  # 23.. the coefficients, in the order of model.airframe.AERO_COEFFICIENTS
N_AERO_COEF = 29
# rosflight_sim's multirotor terms (its section 2.4), 0 when the airframe has none:
P_CD_INDUCED = P_AERO_COEF + N_AERO_COEF  # induced drag, N per N of thrust per m/s
P_GE = P_CD_INDUCED + 1  # ..P_GE + 4: ground effect g0..g4, F = max(0, g0 h^4 + ... + g4) N
N_PARAMS = P_GE + 5
#: Aerodynamics only above this airspeed (m/s), as rosflight_sim.
AERO_MIN_AIRSPEED = 2.0
# Offsets of the coefficients from P_AERO_COEF (model.airframe.AERO_COEFFICIENTS order).
(A_CL0, A_CLA, A_CLQ, A_CLDE, A_CDP, A_CDQ, A_CDDE, A_CY0, A_CYB, A_CYP, A_CYR, A_CYDA,
 A_CYDR, A_CL0_ELL, A_CLB_ELL, A_CLP_ELL, A_CLR_ELL, A_CLDA_ELL, A_CLDR_ELL, A_CM0, A_CMA,
 A_CMQ, A_CMDE, A_CN0, A_CNB, A_CNP, A_CNR, A_CNDA, A_CNDR) = range(N_AERO_COEF)  # fmt: skip

# Entries of the status vector.
ST_LANDED = 0
ST_IMPACT = 1
ST_BATT_V = 2
ST_BATT_I = 3
N_STATUS = 4

#: Index of the first rotor speed in the state vector.
X_OMEGA = 13


def _omega_ss(rot: np.ndarray, i: int, volts: float) -> float:
    a = rot[i, R_A]
    b = rot[i, R_B]
    c = rot[i, R_C]
    if volts <= c:
        return 0.0
    if a == 0.0:
        return float((volts - c) / b)
    return float((-b + math.sqrt(b * b + 4.0 * a * (volts - c))) / (2.0 * a))


def _omega_ss_v(rot: np.ndarray, i: int, volts: float, v_in: float) -> float:
    """Steady speed with the advance-ratio torque at axial inflow ``v_in`` (m/s)."""
    a = rot[i, R_A]
    b = rot[i, R_B] + rot[i, R_B1] * v_in
    c = rot[i, R_C] + rot[i, R_C2] * v_in * v_in
    if a == 0.0:
        w = (volts - c) / b if b > 0.0 else 0.0
    else:
        disc = b * b + 4.0 * a * (volts - c)
        w = (-b + math.sqrt(disc)) / (2.0 * a) if disc > 0.0 else 0.0
    return float(w) if w > 0.0 else 0.0


def _rotor_load(
    rot: np.ndarray, i: int, w: float, v_in: float, health: float, poly: bool
) -> tuple[float, float]:
    """Thrust (N, along the rotor's axis) and drag torque (N m, along it) of rotor ``i`` at
    speed ``w`` (rad/s) and axial inflow ``v_in`` (m/s), scaled by its ``health``.

    With the advance-ratio polynomials, ``C_T(J) rho D^4 w^2 / (4 pi^2)`` written out in ``w``
    and ``v_in``; with a coefficient floor (``R_KT_FLOOR`` > 0), a thrust (torque) whose
    coefficient is at or below 0 is the floor's (rosflight_sim's 1e-4 clamp): at ``w > 0`` the
    coefficient has the sign of the thrust it gives."""
    w2 = w * w
    t = rot[i, R_KT] * w2
    q = rot[i, R_KQ] * w2
    if poly and v_in > 0.0:
        t += rot[i, R_KT1] * v_in * w + rot[i, R_KT2] * v_in * v_in
        q += rot[i, R_KQ1] * v_in * w + rot[i, R_KQ2] * v_in * v_in
    if rot[i, R_KT_FLOOR] > 0.0 and t <= 0.0:
        t = rot[i, R_KT_FLOOR] * w2
    if rot[i, R_KQ_FLOOR] > 0.0 and q <= 0.0:
        q = rot[i, R_KQ_FLOOR] * w2
    return health * t, -rot[i, R_SPIN] * health * q


def ground_effect_force(par: np.ndarray, h: float) -> float:
    """rosflight_sim's ground effect at altitude ``h`` (m): ``max(0, g0 h^4 + g1 h^3 + g2 h^2
    + g3 h + g4)`` N (coefficients ``par[P_GE:P_GE + 5]``), pushing along body ``-z``; it does
    not depend on the thrust."""
    g = par[P_GE] * h + par[P_GE + 1]
    g = g * h + par[P_GE + 2]
    g = g * h + par[P_GE + 3]
    g = g * h + par[P_GE + 4]
    return float(g) if g > 0.0 else 0.0


def _inflow(x: np.ndarray, rot: np.ndarray, par: np.ndarray, i: int) -> float:
    """Axial inflow speed (m/s) of rotor ``i``: the airspeed along its thrust axis, >= 0."""
    qw, qx, qy, qz = x[6], x[7], x[8], x[9]
    vx = x[3] - par[P_WIND]
    vy = x[4] - par[P_WIND + 1]
    vz = x[5] - par[P_WIND + 2]
    # body airspeed = R^T v
    u = (1.0 - 2.0 * (qy * qy + qz * qz)) * vx + 2.0 * (qx * qy + qw * qz) * vy
    u += 2.0 * (qx * qz - qw * qy) * vz
    v = 2.0 * (qx * qy - qw * qz) * vx + (1.0 - 2.0 * (qx * qx + qz * qz)) * vy
    v += 2.0 * (qy * qz + qw * qx) * vz
    w = 2.0 * (qx * qz + qw * qy) * vx + 2.0 * (qy * qz - qw * qx) * vy
    w += (1.0 - 2.0 * (qx * qx + qy * qy)) * vz
    s = u * rot[i, R_AXIS] + v * rot[i, R_AXIS + 1] + w * rot[i, R_AXIS + 2]
    return float(s) if s > 0.0 else 0.0


def _battery(x: np.ndarray, cmd: np.ndarray, rot: np.ndarray, par: np.ndarray) -> float:
    """Battery terminal voltage with the internal resistance (V)."""
    v_oc = par[P_BATT_V]
    rb = par[P_BATT_R]
    if rb <= 0.0:
        return float(v_oc)
    num = v_oc
    den = 1.0
    for i in range(rot.shape[0]):
        r = rot[i, R_RES]
        if r > 0.0 and cmd[i] > 0.0:
            num += rb * cmd[i] * rot[i, R_B] * x[X_OMEGA + i] / r
            den += rb * cmd[i] * cmd[i] / r
    v = num / den
    if v > v_oc:
        v = v_oc
    return float(max(v, 0.0))


def _aero(
    ur: float, vr: float, wr: float, va: float, p: float, q: float, r: float,
    da: float, de: float, dr: float, par: np.ndarray,
) -> tuple[float, float, float, float, float, float]:  # fmt: skip
    """Body force (N) and moment (N m) of rosflight_sim's fixed-wing model (its section 3.6)
    at body airspeed ``(ur, vr, wr)`` (``va`` its norm, m/s), rates ``p, q, r`` (rad/s) and
    deflections ``da, de, dr`` (rad)."""
    c0 = P_AERO_COEF
    alpha = math.atan2(wr, ur)
    s_b = vr / va
    beta = math.asin(1.0 if s_b > 1.0 else (-1.0 if s_b < -1.0 else s_b))
    span = par[P_AERO_B]
    chord = par[P_AERO_C]
    qbar_s = 0.5 * par[P_RHO] * va * va * par[P_AERO_S]
    ca = math.cos(alpha)
    sa = math.sin(alpha)
    cl = par[c0 + A_CL0] + par[c0 + A_CLA] * alpha
    cd = par[c0 + A_CDP] + cl * cl / par[P_AERO_PI_E_AR]
    cx = -cd * ca + cl * sa
    cxq = -par[c0 + A_CDQ] * ca + par[c0 + A_CLQ] * sa
    cxde = -par[c0 + A_CDDE] * ca + par[c0 + A_CLDE] * sa
    cz = -cd * sa - cl * ca
    czq = -par[c0 + A_CDQ] * sa - par[c0 + A_CLQ] * ca
    czde = -par[c0 + A_CDDE] * sa - par[c0 + A_CLDE] * ca
    qn = chord * q / (2.0 * va)
    pn = span * p / (2.0 * va)
    rn = span * r / (2.0 * va)
    fx = qbar_s * (cx + cxq * qn + cxde * de)
    fy = qbar_s * (
        par[c0 + A_CY0] + par[c0 + A_CYB] * beta + par[c0 + A_CYP] * pn + par[c0 + A_CYR] * rn
        + par[c0 + A_CYDA] * da + par[c0 + A_CYDR] * dr
    )  # fmt: skip
    fz = qbar_s * (cz + czq * qn + czde * de)
    lx = qbar_s * span * (
        par[c0 + A_CL0_ELL] + par[c0 + A_CLB_ELL] * beta + par[c0 + A_CLP_ELL] * pn
        + par[c0 + A_CLR_ELL] * rn + par[c0 + A_CLDA_ELL] * da + par[c0 + A_CLDR_ELL] * dr
    )  # fmt: skip
    my = qbar_s * chord * (
        par[c0 + A_CM0] + par[c0 + A_CMA] * alpha + par[c0 + A_CMQ] * qn + par[c0 + A_CMDE] * de
    )  # fmt: skip
    nz = qbar_s * span * (
        par[c0 + A_CN0] + par[c0 + A_CNB] * beta + par[c0 + A_CNP] * pn + par[c0 + A_CNR] * rn
        + par[c0 + A_CNDA] * da + par[c0 + A_CNDR] * dr
    )  # fmt: skip
    return fx, fy, fz, lx, my, nz


def _derivative(
    x: np.ndarray,
    cmd: np.ndarray,
    scmd: np.ndarray,
    volts: float,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    dx: np.ndarray,
    omega_now: np.ndarray,
) -> None:
    n = rot.shape[0]
    m = surf.shape[0]
    qw, qx, qy, qz = x[6], x[7], x[8], x[9]
    p, q, r = x[10], x[11], x[12]
    fx = fy = fz = 0.0
    tx = ty = tz = 0.0
    t_total = 0.0
    poly = par[P_POLY] != 0.0
    for i in range(n):
        if poly:
            v_in = _inflow(x, rot, par, i)
            w_ss = _omega_ss_v(rot, i, cmd[i] * volts, v_in)
        else:
            v_in = 0.0
            w_ss = _omega_ss(rot, i, cmd[i] * volts)
        tau = rot[i, R_TAU]
        if tau > 0.0:
            w = x[X_OMEGA + i]
            dx[X_OMEGA + i] = (w_ss - w) / tau
        else:
            w = w_ss
            dx[X_OMEGA + i] = 0.0
        omega_now[i] = w
        t, qd = _rotor_load(rot, i, w, v_in, health[i], poly)
        t_total += t
        ex, ey, ez = rot[i, R_AXIS], rot[i, R_AXIS + 1], rot[i, R_AXIS + 2]
        rx, ry, rz = rot[i, R_POS], rot[i, R_POS + 1], rot[i, R_POS + 2]
        fxi, fyi, fzi = t * ex, t * ey, t * ez
        fx += fxi
        fy += fyi
        fz += fzi
        tx += ry * fzi - rz * fyi + qd * ex
        ty += rz * fxi - rx * fzi + qd * ey
        tz += rx * fyi - ry * fxi + qd * ez
    da = de = dr = 0.0
    for j in range(m):
        k = X_OMEGA + n + j
        d = x[k]
        da += d * surf[j, S_DEFL]
        de += d * surf[j, S_DEFL + 1]
        dr += d * surf[j, S_DEFL + 2]
        tau = par[P_SERVO_TAU]
        rate = (scmd[j] - d) / tau if tau > 0.0 else (scmd[j] - d) * 1e3
        lim = par[P_SERVO_RATE]
        if rate > lim:
            rate = lim
        elif rate < -lim:
            rate = -lim
        dx[k] = rate
        fx += d * surf[j, S_FORCE]
        fy += d * surf[j, S_FORCE + 1]
        fz += d * surf[j, S_FORCE + 2]
        tx += d * surf[j, S_TORQUE]
        ty += d * surf[j, S_TORQUE + 1]
        tz += d * surf[j, S_TORQUE + 2]
    # rotation body -> NED
    r00 = 1.0 - 2.0 * (qy * qy + qz * qz)
    r01 = 2.0 * (qx * qy - qw * qz)
    r02 = 2.0 * (qx * qz + qw * qy)
    r10 = 2.0 * (qx * qy + qw * qz)
    r11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    r12 = 2.0 * (qy * qz - qw * qx)
    r20 = 2.0 * (qx * qz - qw * qy)
    r21 = 2.0 * (qy * qz + qw * qx)
    r22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    k_ind = par[P_CD_INDUCED]
    if k_ind != 0.0 and t_total != 0.0:
        # rotor induced drag (rosflight_sim): -k T (u_r, v_r, 0), body-axis airspeed
        vx = x[3] - par[P_WIND]
        vy = x[4] - par[P_WIND + 1]
        vz = x[5] - par[P_WIND + 2]
        fx -= k_ind * t_total * (r00 * vx + r10 * vy + r20 * vz)
        fy -= k_ind * t_total * (r01 * vx + r11 * vy + r21 * vz)
    fz -= ground_effect_force(par, -x[2])
    if par[P_AERO] != 0.0:
        vx = x[3] - par[P_WIND]
        vy = x[4] - par[P_WIND + 1]
        vz = x[5] - par[P_WIND + 2]
        ur = r00 * vx + r10 * vy + r20 * vz
        vr = r01 * vx + r11 * vy + r21 * vz
        wr = r02 * vx + r12 * vy + r22 * vz
        va = math.sqrt(ur * ur + vr * vr + wr * wr)
        if va > AERO_MIN_AIRSPEED:
            ax_, ay_, az_, lx, my_, nz = _aero(ur, vr, wr, va, p, q, r, da, de, dr, par)
            fx += ax_
            fy += ay_
            fz += az_
            tx += lx
            ty += my_
            tz += nz
    mass = par[P_MASS]
    ax = (r00 * fx + r01 * fy + r02 * fz) / mass
    ay = (r10 * fx + r11 * fy + r12 * fz) / mass
    az = (r20 * fx + r21 * fy + r22 * fz) / mass + par[P_G]
    cda = par[P_CDA]
    if cda > 0.0:
        vx = x[3] - par[P_WIND]
        vy = x[4] - par[P_WIND + 1]
        vz = x[5] - par[P_WIND + 2]
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        k = 0.5 * par[P_RHO] * cda * speed / mass
        ax -= k * vx
        ay -= k * vy
        az -= k * vz
    dx[0] = x[3]
    dx[1] = x[4]
    dx[2] = x[5]
    dx[3] = ax
    dx[4] = ay
    dx[5] = az
    dx[6] = -0.5 * (qx * p + qy * q + qz * r)
    dx[7] = 0.5 * (qw * p + qy * r - qz * q)
    dx[8] = 0.5 * (qw * q + qz * p - qx * r)
    dx[9] = 0.5 * (qw * r + qx * q - qy * p)
    # Euler's equations: J dw/dt = tau - w x (J w)
    hx = jmat[0, 0] * p + jmat[0, 1] * q + jmat[0, 2] * r
    hy = jmat[1, 0] * p + jmat[1, 1] * q + jmat[1, 2] * r
    hz = jmat[2, 0] * p + jmat[2, 1] * q + jmat[2, 2] * r
    mx = tx - (q * hz - r * hy)
    my = ty - (r * hx - p * hz)
    mz = tz - (p * hy - q * hx)
    dx[10] = jinv[0, 0] * mx + jinv[0, 1] * my + jinv[0, 2] * mz
    dx[11] = jinv[1, 0] * mx + jinv[1, 1] * my + jinv[1, 2] * mz
    dx[12] = jinv[2, 0] * mx + jinv[2, 1] * my + jinv[2, 2] * mz


def _integrate(
    x: np.ndarray,
    st: np.ndarray,
    cmd: np.ndarray,
    scmd: np.ndarray,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    n_sub: int,
    dt: float,
) -> None:
    """Advance ``x`` by ``n_sub`` RK4 steps of ``dt`` s with the commands held."""
    nx = x.shape[0]
    n = rot.shape[0]
    k1 = np.empty(nx)
    k2 = np.empty(nx)
    k3 = np.empty(nx)
    k4 = np.empty(nx)
    xt = np.empty(nx)
    omega = np.empty(max(n, 1))
    for _ in range(n_sub):
        volts = _battery(x, cmd, rot, par)
        st[ST_BATT_V] = volts
        _derivative(x, cmd, scmd, volts, rot, surf, par, jmat, jinv, health, k1, omega)
        if st[ST_LANDED] != 0.0 and k1[5] < 0.0:
            st[ST_LANDED] = 0.0  # the thrust lifts it off
        for j in range(nx):
            xt[j] = x[j] + 0.5 * dt * k1[j]
        _derivative(xt, cmd, scmd, volts, rot, surf, par, jmat, jinv, health, k2, omega)
        for j in range(nx):
            xt[j] = x[j] + 0.5 * dt * k2[j]
        _derivative(xt, cmd, scmd, volts, rot, surf, par, jmat, jinv, health, k3, omega)
        for j in range(nx):
            xt[j] = x[j] + dt * k3[j]
        _derivative(xt, cmd, scmd, volts, rot, surf, par, jmat, jinv, health, k4, omega)
        landed = st[ST_LANDED] != 0.0
        start = 13 if landed else 0
        for j in range(start, nx):
            x[j] = x[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        norm = math.sqrt(x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9])
        for j in range(6, 10):
            x[j] = x[j] / norm
        # rotors without lag sit at their steady speed; the current they draw
        current = 0.0
        poly = par[P_POLY] != 0.0
        for i in range(n):
            if rot[i, R_TAU] <= 0.0:
                if poly:
                    x[X_OMEGA + i] = _omega_ss_v(rot, i, cmd[i] * volts, _inflow(x, rot, par, i))
                else:
                    x[X_OMEGA + i] = _omega_ss(rot, i, cmd[i] * volts)
            res = rot[i, R_RES]
            if res > 0.0:
                amps = (cmd[i] * volts - rot[i, R_B] * x[X_OMEGA + i]) / res
                if amps > 0.0:
                    current += cmd[i] * amps
        st[ST_BATT_I] = current
        if not landed and x[2] >= 0.0:
            speed = x[5] if x[5] > 0.0 else 0.0
            if speed > st[ST_IMPACT]:
                st[ST_IMPACT] = speed
            x[2] = 0.0
            for j in range(3, 6):
                x[j] = 0.0
            for j in range(10, 13):
                x[j] = 0.0
            st[ST_LANDED] = 1.0


#: The steady rotor speed as plain Python (the same float64 operations, so the same bits):
#: :func:`steady_omega` uses it, so that a command that only asks for a few steady speeds
#: (the simulator's thrust table, the preflight check) does not load numba for them.
_omega_ss_py = _omega_ss

if _njit is not None:
    # error_model="numpy": a division by zero gives inf or NaN (caught as "not finite") instead
    # of the checks that cost a third of a physics step.
    _fast = {"cache": True, "error_model": "numpy"}
    _omega_ss = _njit(inline="always", **_fast)(_omega_ss)
    _omega_ss_v = _njit(**_fast)(_omega_ss_v)
    _inflow = _njit(**_fast)(_inflow)
    _rotor_load = _njit(inline="always", **_fast)(_rotor_load)
    ground_effect_force = _njit(**_fast)(ground_effect_force)
    _aero = _njit(**_fast)(_aero)
    _battery = _njit(inline="always", **_fast)(_battery)
    _derivative = _njit(**_fast)(_derivative)
    integrate: Callable[..., None] = _njit(**_fast)(_integrate)
else:  # pragma: no cover
    integrate = _integrate


def rotor_load(
    rot: np.ndarray, i: int, w: float, v_in: float = 0.0, health: float = 1.0
) -> tuple[float, float]:
    """Thrust (N) and drag torque (N m, along the axis) of rotor ``i`` of table ``rot`` at
    speed ``w`` (rad/s) and axial inflow ``v_in`` (m/s): the kernel's own formula."""
    poly = bool(np.any(rot[i, R_KT1 : R_C2 + 1] != 0.0))
    t, q = _rotor_load(rot, i, float(w), float(v_in), float(health), poly)
    return float(t), float(q)


def steady_omega(rot: np.ndarray, i: int, volts: float) -> float:
    """Steady speed (rad/s) of rotor ``i`` of table ``rot`` at ``volts``: the kernel's root,
    run as Python (the same bits; it does not load numba)."""
    return float(_omega_ss_py(rot, i, volts))
