"""The PX4, Betaflight and ArduPilot strategies, each one kernel compiled with numba.

Each strategy is a single-command loop over the actuators (``px4_one``, ``betaflight_one``,
``ardupilot_one``) and a batch wrapper that runs the same loop for every row (``*_batch``), so
one command and a batch give the same bits, and one command costs microseconds, not the
overhead of dozens of small numpy calls. Without numba (or with ``FLIGHTMIX_NO_JIT=1``) the
same functions run as Python.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flightmix.jit import njit as _njit

Array = NDArray[np.float64]


def _gain(v: Array, u: Array, lo: Array, hi: Array, min_entry: float) -> float:
    k_min = 0.0
    k_max = 0.0
    for i in range(u.shape[0]):
        if abs(v[i]) < min_entry:
            continue
        if u[i] < lo[i]:
            k = (lo[i] - u[i]) / v[i]
            k_min = min(k_min, k)
            k_max = max(k_max, k)
        if u[i] > hi[i]:
            k = (hi[i] - u[i]) / v[i]
            k_min = min(k_min, k)
            k_max = max(k_max, k)
    return k_min + k_max


def _desat(
    u: Array, v: Array, lo: Array, hi: Array, increase_only: bool, min_entry: float,
    clamp_half_step: bool,
) -> None:  # fmt: skip
    g = _gain(v, u, lo, hi, min_entry)
    if increase_only and g < 0.0:
        return  # PX4 tests only the first gain; the half step below may be negative
    for i in range(u.shape[0]):
        u[i] += g * v[i]
    g = 0.5 * _gain(v, u, lo, hi, min_entry)
    if increase_only and clamp_half_step and g < 0.0:
        return  # the old flightmix rule: the half step of an increase-only one clamped too
    for i in range(u.shape[0]):
        u[i] += g * v[i]


def _px4_into(
    w: Array, scale: Array, mix_t: Array, lo: Array, hi: Array, hi_yaw: Array, airmode: int,
    min_entry: float, clamp_half_step: bool, u: Array,
) -> None:  # fmt: skip
    """PX4's sequential desaturation of one ``Fz, Qx, Qy, Qz`` command ``w`` (4,), written
    into ``u`` (n,) and clipped to the bounds; ``hi_yaw``: the upper bounds of the yaw
    desaturation (raised by PX4's yaw margin)."""
    n = u.shape[0]
    thrust = mix_t[0]
    roll = mix_t[1]
    pitch = mix_t[2]
    yaw = mix_t[3]
    last = 4 if airmode == 2 else 3
    for i in range(n):
        acc = 0.0
        for a in range(last):
            acc += mix_t[a, i] * (w[a] * scale[a])
        u[i] = acc
    if airmode == 2:
        _desat(u, thrust, lo, hi, False, min_entry, clamp_half_step)
        _desat(u, yaw, lo, hi, False, min_entry, clamp_half_step)
    else:
        if airmode == 0:
            _desat(u, thrust, lo, hi, True, min_entry, clamp_half_step)
            _desat(u, roll, lo, hi, False, min_entry, clamp_half_step)
            _desat(u, pitch, lo, hi, False, min_entry, clamp_half_step)
        else:
            _desat(u, thrust, lo, hi, False, min_entry, clamp_half_step)
        c_yaw = w[3] * scale[3]
        for i in range(n):
            u[i] += c_yaw * yaw[i]
        _desat(u, yaw, lo, hi_yaw, False, min_entry, clamp_half_step)
        _desat(u, thrust, lo, hi, True, min_entry, clamp_half_step)
    for i in range(n):
        u[i] = min(max(u[i], lo[i]), hi[i])


def px4_one(
    w: Array, scale: Array, mix_t: Array, lo: Array, hi: Array, airmode: int, margin: float,
    min_entry: float, clamp_half_step: bool,
) -> Array:  # fmt: skip
    """Actuator values (n,) of PX4's sequential desaturation for one ``Fz, Qx, Qy, Qz``
    command ``w`` (4,, physical units), clipped to the bounds; see :mod:`flightmix.alloc._px4`.

    ``scale`` (4,) turns ``w`` into PX4's normalised control, ``mix_t`` (4, n) is PX4's
    normalised mix transposed (rows thrust, roll, pitch, yaw), ``airmode`` is ``MC_AIRMODE``,
    ``margin`` the fraction of the range yaw may use above the upper bounds. The rule
    variants: ``min_entry``, the smallest normalised entry that takes part in a
    desaturation (PX4: 0.2); ``clamp_half_step``, whether the half step of an increase-only
    desaturation is skipped when negative (PX4: no).
    """
    u = np.empty(mix_t.shape[1])
    hi_yaw = hi + margin * (hi - lo)
    _px4_into(w, scale, mix_t, lo, hi, hi_yaw, airmode, min_entry, clamp_half_step, u)
    return u


def px4_batch(
    w4: Array, scale: Array, mix_t: Array, lo: Array, hi: Array, airmode: int, margin: float,
    min_entry: float, clamp_half_step: bool,
) -> Array:  # fmt: skip
    """:func:`px4_one` for each ``Fz, Qx, Qy, Qz`` row of ``w4`` (N, 4): (N, n)."""
    out = np.empty((w4.shape[0], mix_t.shape[1]))
    hi_yaw = hi + margin * (hi - lo)
    for r in range(w4.shape[0]):
        _px4_into(w4[r], scale, mix_t, lo, hi, hi_yaw, airmode, min_entry, clamp_half_step,
                  out[r])  # fmt: skip
    return out


def _fit_scale(x: Array, s0: Array, v: Array) -> float:
    """Largest k in [0, 1] with some collective fitting ``k x`` (see
    :meth:`flightmix.alloc._collective.Collective.fit_scale`)."""
    n = x.shape[0]
    k = 1.0
    for i in range(n):
        ai = x[i] / v[i]
        c_lo = s0[i] / v[i]
        for j in range(n):
            d = ai - x[j] / v[j]
            if d < 0.0:
                room = (1.0 - s0[j]) / v[j] + c_lo
                k = min(k, room / -d)
    return min(max(k, 0.0), 1.0)


def _interval(x: Array, s0: Array, v: Array) -> tuple[float, float]:
    low = -np.inf
    high = np.inf
    for i in range(x.shape[0]):
        low = max(low, -(s0[i] + x[i]) / v[i])
        high = min(high, (1.0 - s0[i] - x[i]) / v[i])
    return low, high


def betaflight_one(
    w: Array, s0: Array, v: Array, torque: Array, airmode: bool, half_t: float
) -> Array:
    """Normalised values (n_live,) of Betaflight's mix for one ``Fz, Qx, Qy, Qz`` command (see
    :mod:`flightmix.alloc._betaflight`)."""
    n = s0.shape[0]
    t = -w[0]
    x = np.zeros(n)
    for i in range(n):
        x[i] = torque[i, 0] * w[1] + torque[i, 1] * w[2] + torque[i, 2] * w[3]
    k = _fit_scale(x, s0, v)
    for i in range(n):
        x[i] *= k
    low, high = _interval(x, s0, v)
    if k < 1.0:
        if airmode:
            t = half_t
    elif airmode or t > half_t:
        t = min(max(t, low), max(high, low))
    out = np.zeros(n)
    for i in range(n):
        out[i] = min(max(s0[i] + t * v[i] + x[i], 0.0), 1.0)
    return out


def ardupilot_one(
    w: Array, s0: Array, v: Array, torque: Array, thr_mix: float, hover_t: float, half_t: float,
    yaw_min: float, yaw_max: float, t_min: float, t_max: float,
) -> Array:  # fmt: skip
    """Normalised values (n_live,) of ArduPilot's mix for one ``Fz, Qx, Qy, Qz`` command (see
    :mod:`flightmix.alloc._ardupilot`); ``yaw_max``: the yaw of ArduPilot's whole yaw input;
    ``t_min``, ``t_max``: the collectives of ArduPilot's throttle 0 and 1, to which the wanted
    collective is clamped."""
    n = s0.shape[0]
    t_want = min(max(-w[0], t_min), t_max)
    avg_max = min(max(t_want, (1.0 - thr_mix) * t_want + thr_mix * hover_t), t_max)
    best = min(half_t, avg_max)
    rp = np.zeros(n)
    allowed = yaw_max
    for i in range(n):
        rp[i] = torque[i, 0] * w[1] + torque[i, 1] * w[2]
        yf = torque[i, 2]
        if yf != 0.0:
            s_best = s0[i] + best * v[i] + rp[i]
            room = max(1.0 - s_best, 0.0) if w[3] * yf > 0.0 else max(s_best, 0.0)
            allowed = min(allowed, room / abs(yf))
    allowed = max(allowed, yaw_min)
    yaw = min(max(w[3], -allowed), allowed)
    x = np.zeros(n)
    for i in range(n):
        x[i] = rp[i] + yaw * torque[i, 2]
    k = _fit_scale(x, s0, v)
    for i in range(n):  # the lowest motor must fit with the collective at most avg_max
        a = x[i] / v[i]
        if a < 0.0:
            need = -s0[i] / v[i] - avg_max
            k = min(k, need / a if need <= 0.0 else 0.0)
    k = min(max(k, 0.0), 1.0)
    for i in range(n):
        x[i] *= k
    low, high = _interval(x, s0, v)
    t = low if k < 1.0 else min(max(t_want, low), max(high, low))
    out = np.zeros(n)
    for i in range(n):
        out[i] = min(max(s0[i] + t * v[i] + x[i], 0.0), 1.0)
    return out


def betaflight_batch(
    w4: Array, s0: Array, v: Array, torque: Array, airmode: bool, half_t: float
) -> Array:
    """:func:`betaflight_one` for each ``Fz, Qx, Qy, Qz`` row of ``w4`` (N, 4): (N, n_live)."""
    out = np.empty((w4.shape[0], s0.shape[0]))
    for r in range(w4.shape[0]):
        out[r] = betaflight_one(w4[r], s0, v, torque, airmode, half_t)
    return out


def ardupilot_batch(
    w4: Array, s0: Array, v: Array, torque: Array, thr_mix: float, hover_t: float, half_t: float,
    yaw_min: float, yaw_max: float, t_min: float, t_max: float,
) -> Array:  # fmt: skip
    """:func:`ardupilot_one` for each ``Fz, Qx, Qy, Qz`` row of ``w4`` (N, 4): (N, n_live)."""
    out = np.empty((w4.shape[0], s0.shape[0]))
    for r in range(w4.shape[0]):
        out[r] = ardupilot_one(w4[r], s0, v, torque, thr_mix, hover_t, half_t, yaw_min,
                               yaw_max, t_min, t_max)  # fmt: skip
    return out


if _njit is not None:
    _fit_scale = _njit(cache=True, nogil=True)(_fit_scale)
    _interval = _njit(cache=True, nogil=True)(_interval)
    betaflight_one = _njit(cache=True, nogil=True)(betaflight_one)
    ardupilot_one = _njit(cache=True, nogil=True)(ardupilot_one)
    betaflight_batch = _njit(cache=True, nogil=True)(betaflight_batch)
    ardupilot_batch = _njit(cache=True, nogil=True)(ardupilot_batch)
    _gain = _njit(cache=True, nogil=True)(_gain)
    _desat = _njit(cache=True, nogil=True)(_desat)
    _px4_into = _njit(cache=True, nogil=True)(_px4_into)
    px4_one = _njit(cache=True, nogil=True)(px4_one)
    px4_batch = _njit(cache=True, nogil=True)(px4_batch)
