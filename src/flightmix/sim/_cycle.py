"""One control period of the closed loop, compiled with numba: mix, pulses, hold, trace, crash.

:func:`control_cycle` mixes one controller output with the firmware's own compiled mixing loop
(:func:`flightmix.firmware._kernel.mix_row`, the code :class:`flightmix.Mixer` runs), turns the
raw outputs into the whole-microsecond pulse widths the board emits and reads them back as the
ESCs and servos do (:func:`pulse_drive`), writes the trace row, integrates the body over the
period with those outputs held (:func:`flightmix.sim._physics.integrate`: zero-order hold, as
the ESCs and servos see them) and checks the crash rules (:data:`CRASH_IMPACT`, ...).
:func:`control_cycle_outputs` is the same period with another allocator driving some motors.
The state, status and parameter vectors are :mod:`flightmix.sim._physics`'s.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from flightmix.firmware import _kernel as fk
from flightmix.jit import njit as _njit
from flightmix.model._actuator_tables import R_OUT, S_OUT
from flightmix.sim._attitude import euler_into
from flightmix.sim._physics import (
    P_ALLOW_TILT,
    P_BOX,
    P_BOX_HALF,
    P_IMPACT,
    ST_IMPACT,
    X_OMEGA,
    integrate,
)

#: Return codes of :func:`control_cycle`: flying on, or the crash rule the state broke.
OK = 0
CRASH_IMPACT = 1
CRASH_TILT = 2
CRASH_NOT_FINITE = 3
CRASH_BOX = 4

#: Columns of a trace row before the rotor speeds: t, 13 state, 3 Euler, 10 u, 14 raw.
TRACE_FIXED = 1 + 13 + 3 + 10 + 14


def control_cycle(
    t: float,
    u_in: np.ndarray,
    which: int,
    armed: bool,
    mats: np.ndarray,
    live_rows: np.ndarray,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    rho_mixer: float,
    batt_sensed: float,
    x: np.ndarray,
    st: np.ndarray,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    n_sub: int,
    dt_sub: float,
    trace: np.ndarray,
    row: int,
    pulses: bool = True,
) -> int:
    """Mix ``u_in`` (float64 (1, 10)) with the firmware's loop, integrate one control period,
    and write trace row ``row``: ``t``, the state at the start of the period (what the
    controller saw), Euler angles, ``u``, the 14 raw outputs, the rotor speeds. Returns
    :data:`OK` or the ``CRASH_*`` code of the state after the period.

    With ``pulses`` (default) the motors and servos are driven by what the board emits: the
    pulse width in whole microseconds (``1000 + 1000 raw``, truncated, as the firmware writes
    it), read back as the ESC and the servo read it (:func:`pulse_drive`); without, by the
    raw float before the truncation. The trace keeps the raw outputs."""
    raw = np.empty((1, 14), dtype=np.float32)
    pwm = np.empty((1, 14), dtype=np.int32)
    fk.mix_row(
        u_in, 0, mats, live_rows, which, kinds, aux_values, icfg, fcfg, armed,
        np.float32(batt_sensed), np.float32(rho_mixer), raw, pwm,
    )  # fmt: skip
    drive = pulse_drive(pwm) if pulses else raw
    return _advance(t, u_in, raw, drive, x, st, rot, surf, par, jmat, jinv, health, n_sub,
                    dt_sub, trace, row)  # fmt: skip


def pulse_width_us(value: float) -> int:
    """The pulse width (whole microseconds) the board writes for an output ``value`` (0..1,
    clipped; NaN gives 1000): ``1000 + 1000 value`` in float32, truncated, as the firmware's
    output stage (:mod:`flightmix.firmware._kernel`)."""
    one = np.float32(1.0)
    c = np.float32(value)
    c = one if c > one else c
    c = c if c >= np.float32(0.0) else np.float32(0.0)
    return int(np.int32(c * np.float32(1000.0) + np.float32(1000.0)))


def pulse_drive(pwm: np.ndarray) -> np.ndarray:
    """The outputs (float32 (1, 14), 0..1) as the ESCs and servos read the pulse widths ``pwm``
    (int (1, 14), us): ``(pwm - 1000) / 1000``, so a motor gets ``(pwm - 1000) / 1000`` and a
    servo (``2 v - 1``) ``(pwm - 1500) / 500``: rosflight_sim's decoding, in steps of 0.001
    (motors) and 0.002 (servos)."""
    drive = np.empty((1, 14), dtype=np.float32)
    for j in range(14):
        drive[0, j] = np.float32((float(pwm[0, j]) - 1000.0) / 1000.0)
    return drive


def control_cycle_outputs(
    t: float,
    u_in: np.ndarray,
    which: int,
    armed: bool,
    mats: np.ndarray,
    live_rows: np.ndarray,
    kinds: np.ndarray,
    aux_values: np.ndarray,
    icfg: np.ndarray,
    fcfg: np.ndarray,
    rho_mixer: float,
    batt_sensed: float,
    channels: np.ndarray,
    values: np.ndarray,
    x: np.ndarray,
    st: np.ndarray,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    n_sub: int,
    dt_sub: float,
    trace: np.ndarray,
    row: int,
    pulses: bool = True,
) -> int:
    """:func:`control_cycle` with the raw outputs on ``channels`` (int (k,)) replaced by
    ``values`` (float32 (k,)) after the firmware's mix: another allocator drives those motors,
    and the firmware's loop the rest (servos, aux outputs). Their pulse widths are the
    firmware's (``1000 + 1000 value``, truncated)."""
    raw = np.empty((1, 14), dtype=np.float32)
    pwm = np.empty((1, 14), dtype=np.int32)
    fk.mix_row(
        u_in, 0, mats, live_rows, which, kinds, aux_values, icfg, fcfg, armed,
        np.float32(batt_sensed), np.float32(rho_mixer), raw, pwm,
    )  # fmt: skip
    for j in range(channels.shape[0]):
        raw[0, channels[j]] = values[j]
        pwm[0, channels[j]] = pulse_width_us(values[j])
    drive = pulse_drive(pwm) if pulses else raw
    return _advance(t, u_in, raw, drive, x, st, rot, surf, par, jmat, jinv, health, n_sub,
                    dt_sub, trace, row)  # fmt: skip


def _advance(
    t: float,
    u_in: np.ndarray,
    raw: np.ndarray,
    drive: np.ndarray,
    x: np.ndarray,
    st: np.ndarray,
    rot: np.ndarray,
    surf: np.ndarray,
    par: np.ndarray,
    jmat: np.ndarray,
    jinv: np.ndarray,
    health: np.ndarray,
    n_sub: int,
    dt_sub: float,
    trace: np.ndarray,
    row: int,
) -> int:
    """The outputs ``drive`` (float32 (1, 14), as the ESCs and servos read them) held over one
    control period: trace row ``row`` written (with the raw outputs ``raw``), the body
    integrated, the crash rules checked (see :func:`control_cycle`)."""
    n = rot.shape[0]
    m = surf.shape[0]
    cmd = np.empty(max(n, 1))
    scmd = np.empty(max(m, 1))
    for i in range(n):
        v = float(drive[0, int(rot[i, R_OUT])])
        cmd[i] = 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)
    for j in range(m):
        scmd[j] = 2.0 * float(drive[0, int(surf[j, S_OUT])]) - 1.0
    trace[row, 0] = t
    for j in range(13):
        trace[row, 1 + j] = x[j]
    euler_into(x, trace[row], 14)
    for j in range(10):
        trace[row, 17 + j] = u_in[0, j]
    for j in range(14):
        trace[row, 27 + j] = raw[0, j]
    for i in range(n):
        trace[row, TRACE_FIXED + i] = x[X_OMEGA + i]
    integrate(x, st, cmd, scmd, rot, surf, par, jmat, jinv, health, n_sub, dt_sub)
    if st[ST_IMPACT] > par[P_IMPACT]:
        return CRASH_IMPACT
    if par[P_ALLOW_TILT] == 0.0 and 1.0 - 2.0 * (x[7] * x[7] + x[8] * x[8]) < 0.0:
        return CRASH_TILT
    for j in range(x.shape[0]):
        if not math.isfinite(x[j]):
            return CRASH_NOT_FINITE
    for j in range(3):
        if abs(x[j] - par[P_BOX + j]) > par[P_BOX_HALF]:
            return CRASH_BOX
    return OK


if _njit is not None:
    # error_model="numpy", as the physics (flightmix.sim._physics): a division by zero gives
    # inf or NaN (caught as "not finite").
    _fast = {"cache": True, "error_model": "numpy"}
    _advance = _njit(**_fast)(_advance)
    pulse_drive = _njit(**_fast)(pulse_drive)
    pulse_width_us = _njit(**_fast)(pulse_width_us)
    control_cycle_compiled: Callable[..., int] = _njit(**_fast)(control_cycle)
    control_cycle_outputs_compiled: Callable[..., int] = _njit(**_fast)(control_cycle_outputs)
else:  # pragma: no cover
    control_cycle_compiled = control_cycle
    control_cycle_outputs_compiled = control_cycle_outputs


def motor_command_from_pwm(pwm_us: float) -> float:
    """The motor command (0..1) an ESC reads from a pulse of ``pwm_us`` microseconds, as
    rosflight_sim decodes it: ``(pwm - 1000) / 1000``, clipped."""
    return min(max((float(pwm_us) - 1000.0) / 1000.0, 0.0), 1.0)


def servo_command_from_pwm(pwm_us: float) -> float:
    """The servo command (-1..1) of a pulse of ``pwm_us`` microseconds, as rosflight_sim decodes
    it: ``(pwm - 1500) / 500``, clipped."""
    return min(max((float(pwm_us) - 1500.0) / 500.0, -1.0), 1.0)
