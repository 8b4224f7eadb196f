"""The mathematics of one PID loop of the designed gains (:mod:`flightmix.design._gains`):
the gains that place the closed-loop poles, the highest target the motor lag allows, the
phase and gain margins, and the angle loops' gain boost; the targets asked for
(:func:`parse_bandwidth`); with the constants of the rule.

Units: inertia ``j`` in kg m^2, lags in s, ``omega`` in rad/s, gains in N m per rad (P),
N m per rad s (I), N m s per rad (D).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from flightmix.errors import DesignError

__all__ = [
    "DAMPING",
    "DEFAULT_MOTOR_TIME_CONSTANT_S",
    "FAST_POLE_RATIO",
    "INERTIA_FACTOR",
    "INTEGRAL_RATIO",
    "LOOP_DELAY_S",
    "MAX_LOOP_GAIN_BOOST",
    "MIN_BANDWIDTH_HZ",
    "MIN_FAST_POLE_RATIO",
    "MIN_GAIN_MARGIN_DB",
    "MIN_PHASE_MARGIN_DEG",
    "REFERENCE_ANGLE_RAD",
    "REFERENCE_YAW_RATE_RAD_S",
    "angle_gains",
    "capped_omega",
    "loop_gain_boost",
    "loop_margins",
    "p_gain_of",
    "parse_bandwidth",
    "rate_gains",
    "target_omega",
]

#: Damping ratio of the dominant closed-loop pole pair of every loop.
DAMPING = 0.7
#: The default rule's angle-loop gain boost (:func:`loop_gain_boost`): at most this factor ...
MAX_LOOP_GAIN_BOOST = 3.0
#: ... keeping at least this phase margin (deg) ...
MIN_PHASE_MARGIN_DEG = 35.0
#: ... and this gain margin (dB).
MIN_GAIN_MARGIN_DB = 12.0
#: The angle loops' integral pole, as a fraction of the target bandwidth.
INTEGRAL_RATIO = 0.25
#: The fast real pole is kept at least this many times the target bandwidth (default target).
FAST_POLE_RATIO = 2.0
#: A user target may bring the fast pole down to this many times the bandwidth, not lower.
MIN_FAST_POLE_RATIO = 1.0
#: Added to the motor time constant as a lag (s): 1.5 control cycles at 500 Hz.
LOOP_DELAY_S = 0.003
#: Motor time constant assumed when the airframe gives none (s).
DEFAULT_MOTOR_TIME_CONSTANT_S = 0.05
#: Without ``inertia_kg_m2``: ``J = INERTIA_FACTOR * mass * mean squared rotor distance``
#: from each axis (the example multirotors have 0.35 .. 0.45; the low end gives softer gains).
INERTIA_FACTOR = 0.35
#: Reference steps: the torque the P term asks for such a step is kept within the authority.
REFERENCE_ANGLE_RAD = 0.4
REFERENCE_YAW_RATE_RAD_S = 0.75
#: Lowest target a user may ask for (Hz).
MIN_BANDWIDTH_HZ = 0.05

_TWO_PI = 2.0 * math.pi


def angle_gains(
    j: float, lag_s: float, omega: float, zeta: float
) -> tuple[float, float, float, float]:
    """(P, I, D, fast pole rad/s) of the angle loop of inertia ``j`` for the target ``omega``."""
    wi = INTEGRAL_RATIO * omega
    a = 1.0 / lag_s - 2.0 * zeta * omega - wi
    poly = np.polymul(np.poly([-a, -wi]), [1.0, 2.0 * zeta * omega, omega * omega])
    scale = lag_s * j
    return scale * float(poly[3]), scale * float(poly[4]), scale * float(poly[2]), a


def rate_gains(j: float, lag_s: float, omega: float, zeta: float) -> tuple[float, float, float]:
    """(P, I, fast pole rad/s) of the rate loop of inertia ``j`` for the target ``omega``."""
    a = 1.0 / lag_s - 2.0 * zeta * omega
    scale = lag_s * j
    return scale * (omega * omega + 2.0 * zeta * omega * a), scale * a * omega * omega, a


def _default_omega(lag_s: float, zeta: float, angle: bool) -> float:
    """The highest omega whose fast pole is FAST_POLE_RATIO x omega (rad/s)."""
    return 1.0 / (lag_s * (FAST_POLE_RATIO + 2.0 * zeta + (INTEGRAL_RATIO if angle else 0.0)))


def _max_omega(lag_s: float, zeta: float, angle: bool) -> float:
    """The highest omega a user target may ask for (fast pole MIN_FAST_POLE_RATIO x omega)."""
    return 1.0 / (lag_s * (MIN_FAST_POLE_RATIO + 2.0 * zeta + (INTEGRAL_RATIO if angle else 0.0)))


def loop_margins(
    j: float, motor_lag_s: float, delay_s: float, p: float, i: float, d: float, angle: bool
) -> tuple[float, float, float]:
    """Gain crossover (Hz), phase margin (deg) and upper gain margin (dB) of one loop.

    The loop is broken at the torque command: ``L(s) = C(s) G(s)`` with
    ``C = D s^2 + P s + I`` over ``s`` and ``G = exp(-s delay) / (J s^2 (T s + 1))`` for an
    angle loop, ``C = P s + I`` over ``s`` and ``G = exp(-s delay) / (J s (T s + 1))`` for a rate
    loop. Evaluated on a log grid of 0.01 .. 1000 Hz.

    >>> fc, pm, gm = loop_margins(0.015, 0.03, 0.003, 1.0, 1.6, 0.175, True)
    >>> round(fc, 2), round(pm), round(gm)
    (1.85, 41, 28)
    """
    w = _TWO_PI * np.logspace(-2, 3, 6000)
    s = 1j * w
    c = (d * s * s + p * s + i) / s if angle else (p * s + i) / s
    plant = (
        1.0 / (j * s * s * (motor_lag_s * s + 1.0))
        if angle
        else 1.0 / (j * s * (motor_lag_s * s + 1.0))
    )
    mag = np.abs(c * plant)
    # a continuous phase: the integrator and the rigid body, the zeros, the lag, the delay
    zeros = np.unwrap(np.angle(d * s * s + p * s + i if angle else p * s + i))
    phase = -math.pi * (1.5 if angle else 1.0) + zeros - np.arctan(motor_lag_s * w) - w * delay_s
    above = mag >= 1.0
    k = int(np.nonzero(above)[0][-1]) if above.any() else 0
    crossover = float(w[k]) / _TWO_PI
    pm = math.degrees(float(phase[k]) + math.pi)
    # the upper gain margin: where the phase falls through -180 deg above the crossover
    down = np.nonzero((phase[k:-1] > -math.pi) & (phase[k + 1 :] <= -math.pi))[0]
    gm = math.inf if not down.size else -20.0 * math.log10(float(mag[k + int(down[0])]))
    return crossover, pm, gm


def loop_gain_boost(
    j: float, motor_lag_s: float, p: float, i: float, d: float, p_limit: float
) -> float:
    """The largest factor ``k`` in 1 .. :data:`MAX_LOOP_GAIN_BOOST` (steps of 0.05) by which an
    angle loop's P, I and D may all be multiplied while the phase margin stays at least
    :data:`MIN_PHASE_MARGIN_DEG`, the gain margin at least :data:`MIN_GAIN_MARGIN_DB` and
    ``k P`` at most ``p_limit`` (N m per rad: the authority over the reference step).

    The pole placement keeps the fast pole at twice the bandwidth, which leaves the loop far
    from its margins (the example quad: 43 deg, 28 dB) and too soft against a CG offset at
    lift-off: a 3 cm offset tilted it 62 deg. Multiplying the loop gain moves the crossover up
    at little cost in phase.

    >>> round(loop_gain_boost(0.015, 0.03, 0.836, 1.176, 0.1587, 100.0), 2)
    3.0
    >>> loop_gain_boost(0.015, 0.03, 0.836, 1.176, 0.1587, 0.8)
    1.0
    """
    best = 1.0
    for k in np.arange(1.0, MAX_LOOP_GAIN_BOOST + 1e-9, 0.05):
        _, pm, gm = loop_margins(j, motor_lag_s, LOOP_DELAY_S, k * p, k * i, k * d, True)
        if pm < MIN_PHASE_MARGIN_DEG or gm < MIN_GAIN_MARGIN_DB or k * p > p_limit:
            break
        best = float(k)
    return best


def target_omega(asked_hz: float | None, lag: float, zeta: float, angle: bool, label: str) -> float:
    """The loop's target (rad/s): the default rule's for ``asked_hz`` ``None``, else the one
    asked for (Hz), refused above what the lag (s, delay included) allows for ``label``."""
    if asked_hz is None:
        return _default_omega(lag, zeta, angle)
    omega = _TWO_PI * float(asked_hz)
    top = _max_omega(lag, zeta, angle)
    if omega > top * (1.0 + 1e-9):
        raise DesignError(
            f"--bandwidth-hz: {label} {asked_hz:g} Hz is more than the motor lag allows "
            f"({lag - LOOP_DELAY_S:g} s + {LOOP_DELAY_S:g} s of loop delay): at most "
            f"{top / _TWO_PI:.3g} Hz"
        )
    return omega


def p_gain_of(j: float, lag: float, zeta: float, angle: bool) -> Callable[[float], float]:
    """omega -> the P gain of the angle (or rate) loop of inertia ``j``."""

    def p(omega: float) -> float:
        if angle:
            return angle_gains(j, lag, omega, zeta)[0]
        return rate_gains(j, lag, omega, zeta)[0]

    return p


def capped_omega(f: Callable[[float], float], limit: float, omega: float) -> float:
    """The largest omega <= ``omega`` whose P gain ``f(omega)`` is at most ``limit``
    (P grows with omega over the range used; bisection)."""
    if f(omega) <= limit:
        return omega
    lo, hi = 0.0, omega
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if f(mid) <= limit:
            lo = mid
        else:
            hi = mid
    return max(lo, _TWO_PI * MIN_BANDWIDTH_HZ)


def parse_bandwidth(text: str) -> tuple[float | None, float | None]:
    """``"ROLLPITCH[,YAW]"`` (Hz) as a pair; an empty field keeps the default rule.

    >>> parse_bandwidth("2"), parse_bandwidth("2,1.5"), parse_bandwidth(",1")
    ((2.0, None), (2.0, 1.5), (None, 1.0))

    Raises
    ------
    DesignError
        Not one or two numbers (Hz) of at least :data:`MIN_BANDWIDTH_HZ`.
    """
    parts = [x.strip() for x in str(text).split(",")]
    if not 1 <= len(parts) <= 2:
        raise DesignError(
            f"--bandwidth-hz: expected ROLLPITCH[,YAW] in Hz, e.g. 1.5 or 1.5,1, got {text!r}"
        )
    out: list[float | None] = []
    for part in parts:
        if not part:
            out.append(None)
            continue
        try:
            value = float(part)
        except ValueError:
            raise DesignError(
                f"--bandwidth-hz: expected ROLLPITCH[,YAW] in Hz, e.g. 1.5 or 1.5,1, got {text!r}"
            ) from None
        if not math.isfinite(value) or value < MIN_BANDWIDTH_HZ:
            raise DesignError(
                f"--bandwidth-hz: a bandwidth must be at least {MIN_BANDWIDTH_HZ:g} Hz, got "
                f"{part!r}"
            )
        out.append(value)
    while len(out) < 2:
        out.append(None)
    return out[0], out[1]
