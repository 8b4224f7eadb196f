"""The controller's per-cycle arithmetic (``Controller::run`` and its five PIDs), in float32.

One compiled function, :func:`control_cycle`, does what the firmware's ``Controller::run(dt)``
does for one control cycle (reference §7.4, §7.5): the integration gate, the three torque loops
(rate form with the dirty derivative on the measurement, angle form with the gyro rate), the
throttle scaling and the equilibrium offsets. Every operation is a binary32 operation, in the
firmware's order. With numba (the default) it costs about a microsecond per call; without it
(``FLIGHTMIX_NO_JIT=1``) the same code runs on numpy float32 scalars and gives the same bits.

All controller state lives in one float32 array ``buf`` (layout below) so a call passes few
arguments; :class:`flightmix.firmware._controller.Controller` owns it and keeps it in sync with the
parameters. The kernel can also be called from other numba code (a compiled simulation loop).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from flightmix.jit import njit as _njit

#: Command channel types (reference §1).
RATE = 0
ANGLE = 1
THROTTLE = 2
PASSTHROUGH = 3

#: The five PIDs, in this order everywhere (also the order of the corpus's ``pid`` record).
PID_NAMES = ("roll_angle", "roll_rate", "pitch_angle", "pitch_rate", "yaw_rate")
PID_ROLL_ANGLE = 0
PID_ROLL_RATE = 1
PID_PITCH_ANGLE = 2
PID_PITCH_RATE = 3
PID_YAW_RATE = 4

# Layout of ``buf`` (float32).
G0 = 0  # gains of PID j: kp, ki, kd, tau at G0 + 4 j
S0 = 20  # state of PID j: integrator, differentiator, prev_x at S0 + 3 j
L_MAX_THR = 35  # RC_MAX_THR (live)
L_MAX_THRUST = 36  # max_thrust (N)
L_EQ = 37  # X_EQ_TORQUE, Y_EQ_TORQUE, Z_EQ_TORQUE (live) at 37, 38, 39
L_USE_MOTOR = 40  # USE_MOTOR_PARAM != 0, as 1.0 / 0.0 (live)
U0 = 41  # the controller output u[0..9] at 41..50
T0 = 51  # combined command channel types (as float32: 0 RATE .. 3 PASSTHROUGH) at 51..60
V0 = 61  # combined command channel values at 61..70
BUF_SIZE = 71

_F0 = np.float32(0.0)
_F2 = np.float32(2.0)
_F_THROTTLE_HIGH = np.float32(0.1)  # 0.1f
_F_DERIV_MIN_DT = np.float32(0.0001)  # 0.0001f
_F_US = np.float32(1e-6)  # 1e-6f


def _pid_common(
    buf: Any, j: int, dt: Any, x: Any, x_c: Any, xdot: Any, update_i: bool
) -> Any:  # pragma: no cover - compiled
    g = G0 + 4 * j
    s = S0 + 3 * j
    kp = buf[g]
    ki = buf[g + 1]
    kd = buf[g + 2]
    e = x_c - x
    p_term = e * kp
    d_term = kd * xdot if kd > _F0 else _F0
    if ki > _F0 and update_i:
        buf[s] = buf[s] + e * dt
        i_term = ki * buf[s]
    else:
        i_term = _F0
    # Saturation limits are +-inf (reference §7.5 step 5): the clamp and anti-windup never act.
    return (p_term - d_term) + i_term


def _pid_rate(
    buf: Any, j: int, dt: Any, x: Any, x_c: Any, update_i: bool
) -> Any:  # pragma: no cover - compiled
    s = S0 + 3 * j
    if dt > _F_DERIV_MIN_DT:
        two_tau = _F2 * buf[G0 + 4 * j + 3]
        a = two_tau - dt
        b = two_tau + dt
        buf[s + 1] = (a / b) * buf[s + 1] + (_F2 / b) * (x - buf[s + 2])
        xdot = buf[s + 1]
    else:
        xdot = _F0
    buf[s + 2] = x
    return _pid_common(buf, j, dt, x, x_c, xdot, update_i)


def _torques(
    buf: Any,
    types: Any,
    values: Any,
    dt: Any,
    update_i: bool,
    roll: Any,
    pitch: Any,
    p: Any,
    q: Any,
    r: Any,
) -> tuple[Any, Any, Any]:  # pragma: no cover - compiled
    t = types[3]
    if t == RATE:
        tx = _pid_rate(buf, PID_ROLL_RATE, dt, p, values[3], update_i)
    elif t == ANGLE:
        tx = _pid_common(buf, PID_ROLL_ANGLE, dt, roll, values[3], p, update_i)
    else:
        tx = values[3]
    t = types[4]
    if t == RATE:
        ty = _pid_rate(buf, PID_PITCH_RATE, dt, q, values[4], update_i)
    elif t == ANGLE:
        ty = _pid_common(buf, PID_PITCH_ANGLE, dt, pitch, values[4], q, update_i)
    else:
        ty = values[4]
    # No yaw-angle loop: any type but RATE (ANGLE included) passes the value as a torque.
    tz = _pid_rate(buf, PID_YAW_RATE, dt, r, values[5], update_i) if types[5] == RATE else values[5]
    return tx, ty, tz


def control_cycle(
    diff_us: int,
    armed: bool,
    roll: float,
    pitch: float,
    p: float,
    q: float,
    r: float,
    buf: Any,
) -> tuple[float, float, float, float, float, float, float, float, float, float, float]:
    """One ``Controller::run(dt)`` on the combined command held in ``buf``.

    Parameters
    ----------
    diff_us
        IMU timestamp difference (us), >= 0 (the caller handles the first sample and time going
        backwards, reference §9). dt = f32(f32(diff_us) * 1e-6f).
    armed
        The state machine's armed flag (gates the integrators).
    roll, pitch, p, q, r
        Estimator state (rad, rad/s); rounded to float32 here.
    buf : float32 (BUF_SIZE,)
        Gains, PID state, live parameters, the combined command (types at ``T0``, values at
        ``V0``) and the output u at ``U0`` (module layout constants).

    Returns
    -------
    tuple
        (dt (s), u0, ..., u9): dt and the new output, also written to ``buf[U0:U0 + 10]``.
    """  # pragma: no cover - compiled
    types = buf[T0 : T0 + 10]
    values = buf[V0 : V0 + 10]
    dt = np.float32(np.float32(diff_us) * _F_US)
    throttle_high = (
        values[0] > _F_THROTTLE_HIGH or values[1] > _F_THROTTLE_HIGH or values[2] > _F_THROTTLE_HIGH
    )
    update_i = armed and throttle_high and float(dt) < 0.01
    tx, ty, tz = _torques(
        buf,
        types,
        values,
        dt,
        update_i,
        np.float32(roll),
        np.float32(pitch),
        np.float32(p),
        np.float32(q),
        np.float32(r),
    )
    max_thr = buf[L_MAX_THR]
    use_motor = buf[L_USE_MOTOR] != _F0
    max_thrust = buf[L_MAX_THRUST]
    for i in range(3):
        v = values[i]
        if types[i] == THROTTLE:
            f = v * max_thr if i < 2 else (-v) * max_thr
            if use_motor:
                f = f * max_thrust
            buf[U0 + i] = f
        else:
            buf[U0 + i] = v
    buf[U0 + 3] = tx + buf[L_EQ]
    buf[U0 + 4] = ty + buf[L_EQ + 1]
    buf[U0 + 5] = tz + buf[L_EQ + 2]
    for i in range(6, 10):
        buf[U0 + i] = values[i]
    u = buf[U0 : U0 + 10]
    return (
        float(dt),
        float(u[0]),
        float(u[1]),
        float(u[2]),
        float(u[3]),
        float(u[4]),
        float(u[5]),
        float(u[6]),
        float(u[7]),
        float(u[8]),
        float(u[9]),
    )


def capture_torques(types: Any, values: Any, buf: Any) -> tuple[float, float, float]:
    """The torque logic run once with dt = 0, no integration and a zero state (reference §7.7).

    Side effects as in the firmware: each rate PID that runs gets ``prev_x = 0``.
    """  # pragma: no cover - compiled
    z = np.float32(0.0)
    tx, ty, tz = _torques(buf, types, values, z, False, z, z, z, z, z)
    return float(tx), float(ty), float(tz)


if _njit is not None:
    _opts: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}
    _pid_common = _njit(inline="always", **_opts)(_pid_common)
    _pid_rate = _njit(inline="always", **_opts)(_pid_rate)
    _torques = _njit(**_opts)(_torques)
    control_cycle = _njit(**_opts)(control_cycle)
    capture_torques = _njit(**_opts)(capture_torques)
