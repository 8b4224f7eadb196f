"""Controller gains that fit the vehicle: pole placement on inertia, motor lag and authority.

:func:`design_gains` turns what the design knows of the vehicle (inertia per axis, torque
authority at hover per axis, the motor time constant) into the firmware's PID gains
(``PID_ROLL_ANG_*``, ``PID_PITCH_ANG_*``, ``PID_ROLL_RATE_*``, ``PID_PITCH_RATE_*``,
``PID_YAW_RATE_*``) for a stated target bandwidth per loop, and says how (:attr:`Gains.how`,
:func:`report_lines`). ``flightmix design`` writes them into the parameter file
(``--bandwidth-hz ROLLPITCH[,YAW]`` changes the target; ``--set`` still overrides any gain).

The loops, as the firmware runs them (:mod:`flightmix.firmware._controller_kernel`)
-------------------------------------------------------------------------------
- *Angle* (roll, pitch; offboard or RC angle mode): one PID straight to torque,
  ``tau = P (theta_c - theta) + I int(theta_c - theta) - D p`` (D on the gyro rate, no
  inner rate loop, no output limit).
- *Rate* (yaw always; roll and pitch in rate mode): ``tau = P (r_c - r) + I int(r_c - r)``
  (D on the filtered derivative of the rate; the design leaves it 0).

The plant per axis is ``J s^2 theta = tau_actual`` (``J s r = tau_actual`` for a rate) with the
rotors' speed lag as a first-order lag ``1 / (T s + 1)``, ``T`` = the motor time constant plus
:data:`LOOP_DELAY_S` (one control cycle of latency and half a cycle of zero-order hold at
500 Hz). Closing the loops gives the characteristic polynomials

- angle: ``T J s^4 + J s^3 + D s^2 + P s + I``,
- rate:  ``T J s^3 + J s^2 + P s + I``,

whose ``s^{n-1}`` coefficient over the leading one is fixed at ``1 / T``: the motor lag fixes the
sum of the closed-loop poles. The gains place the poles at

- angle: a pair at ``omega`` (the target bandwidth, rad/s) with damping ``zeta`` =
  :data:`DAMPING`, an integral pole at ``omega * INTEGRAL_RATIO`` and the rest,
  ``a = 1/T - 2 zeta omega - omega INTEGRAL_RATIO``, on a fast real pole;
- rate: a pair at ``omega`` with damping :data:`DAMPING` and ``a = 1/T - 2 zeta omega``.

The default target is the highest ``omega`` that keeps the fast pole at least
:data:`FAST_POLE_RATIO` times ``omega`` (so the pair dominates the response), lowered where the
torque the P term asks for a reference step (:data:`REFERENCE_ANGLE_RAD`,
:data:`REFERENCE_YAW_RATE_RAD_S`) would exceed the torque authority at hover. With the default
rule the angle loops' gain (P, I and D together) is then raised by the largest factor up to
:data:`MAX_LOOP_GAIN_BOOST` that keeps the phase margin at least :data:`MIN_PHASE_MARGIN_DEG`,
the gain margin at least :data:`MIN_GAIN_MARGIN_DB` and the P torque for the reference step
within the authority (:func:`loop_gain_boost`): the placed poles leave the loop soft against a
CG offset at lift-off. A target above
what the motor lag allows (``a <= 0``, or the fast pole slower than the pair) is refused with a
:class:`~flightmix.errors.DesignError`. Phase and gain margins are computed for the loop broken
at the torque command with the motor lag and the delay kept apart
(:func:`loop_margins`).

Units: gains in N m per rad (P), N m per rad s (I), N m s per rad (D) for the physical mixer
(``USE_MOTOR_PARAM = 1``); for a normalised mixer divided by the torque one unit of command
gives at hover (N m per unit), so they are in command units per rad.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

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
    "MIN_GAIN_MARGIN_DB",
    "MIN_PHASE_MARGIN_DEG",
    "REFERENCE_ANGLE_RAD",
    "REFERENCE_YAW_RATE_RAD_S",
    "Gains",
    "LoopGains",
    "design_gains",
    "estimated_inertia",
    "loop_gain_boost",
    "loop_margins",
    "parse_bandwidth",
    "report_lines",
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

_AXES = ("roll", "pitch", "yaw")
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class LoopGains:
    """One PID loop's gains and what they were placed for.

    Attributes
    ----------
    param
        The parameter prefix (``PID_ROLL_ANG``, ``PID_YAW_RATE``, ...).
    kind
        ``"angle"`` or ``"rate"``.
    axis
        ``"roll"``, ``"pitch"`` or ``"yaw"``.
    p, i, d
        The gains, in the mixer's torque unit (see the module).
    bandwidth_hz
        The pole pair's natural frequency (Hz).
    damping
        The pair's damping ratio.
    fast_pole_hz
        The remaining real pole (Hz).
    crossover_hz, phase_margin_deg, gain_margin_db
        Gain crossover and margins of the loop (motor lag and delay, :func:`loop_margins`);
        ``gain_margin_db`` is how much the gain can rise before instability (inf: never).
    boost
        The factor P, I and D were multiplied by after the pole placement
        (:func:`loop_gain_boost`; 1: the placed poles as they are).
    """

    param: str
    kind: str
    axis: str
    p: float
    i: float
    d: float
    bandwidth_hz: float
    damping: float
    fast_pole_hz: float
    crossover_hz: float
    phase_margin_deg: float
    gain_margin_db: float
    boost: float = 1.0


@dataclass(frozen=True)
class Gains:
    """The designed gains of the five PIDs and how they were chosen.

    Attributes
    ----------
    loops
        Roll angle, roll rate, pitch angle, pitch rate, yaw rate (:class:`LoopGains`).
    bandwidth_hz
        The targets (roll/pitch, yaw), Hz, as used.
    asked_hz
        The targets asked for (``None``: the default rule).
    inertia_kg_m2
        Jxx, Jyy, Jzz used; ``inertia_estimated`` when estimated from the rotors.
    motor_time_constant_s
        The motor lag used; ``motor_time_constant_assumed`` when the airframe gave none.
    authority_nm
        Torque authority at hover per axis (N m; the smaller of the two directions).
    torque_per_unit_nm
        N m per unit of torque command (1 for the physical mixer).
    how
        Short lines saying how the gains were chosen.
    """

    loops: tuple[LoopGains, ...]
    bandwidth_hz: tuple[float, float]
    asked_hz: tuple[float | None, float | None]
    inertia_kg_m2: tuple[float, float, float]
    inertia_estimated: bool
    motor_time_constant_s: float
    motor_time_constant_assumed: bool
    authority_nm: tuple[float, float, float]
    torque_per_unit_nm: tuple[float, float, float]
    how: tuple[str, ...]

    def params(self) -> dict[str, float]:
        """``{PID_..._P: value, ...}``: the 15 gain parameters."""
        out: dict[str, float] = {}
        for loop in self.loops:
            out[loop.param + "_P"] = loop.p
            out[loop.param + "_I"] = loop.i
            out[loop.param + "_D"] = loop.d
        return out

    def loop(self, param: str) -> LoopGains:
        """The loop with parameter prefix ``param`` (e.g. ``PID_ROLL_ANG``)."""
        for loop in self.loops:
            if loop.param == param:
                return loop
        raise KeyError(param)


# -- the mathematics ----------------------------------------------------------------------------
def _angle_gains(
    j: float, lag_s: float, omega: float, zeta: float
) -> tuple[float, float, float, float]:
    """(P, I, D, fast pole rad/s) of the angle loop of inertia ``j`` for the target ``omega``."""
    wi = INTEGRAL_RATIO * omega
    a = 1.0 / lag_s - 2.0 * zeta * omega - wi
    poly = np.polymul(np.poly([-a, -wi]), [1.0, 2.0 * zeta * omega, omega * omega])
    scale = lag_s * j
    return scale * float(poly[3]), scale * float(poly[4]), scale * float(poly[2]), a


def _rate_gains(j: float, lag_s: float, omega: float, zeta: float) -> tuple[float, float, float]:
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


def estimated_inertia(
    mass_kg: float, rotor_positions_m: Sequence[Sequence[float]]
) -> tuple[float, float, float]:
    """``INERTIA_FACTOR * mass * mean(distance^2)`` of the rotors from each body axis (kg m^2).

    >>> [round(x, 4) for x in estimated_inertia(1.6, [[0.2, 0.2, 0], [-0.2, -0.2, 0]])]
    [0.0224, 0.0224, 0.0448]
    """
    pos = np.asarray(rotor_positions_m, dtype=float).reshape(-1, 3)
    if not pos.size:
        raise DesignError("no rotors: cannot estimate the inertia for the gains")
    x2, y2, z2 = (float(np.mean(pos[:, k] ** 2)) for k in range(3))
    f = INERTIA_FACTOR * float(mass_kg)
    return f * (y2 + z2), f * (x2 + z2), f * (x2 + y2)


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


def design_gains(
    inertia_kg_m2: Sequence[float] | None,
    authority_nm: Sequence[float],
    motor_time_constant_s: float | None,
    *,
    bandwidth_hz: tuple[float | None, float | None] = (None, None),
    torque_per_unit_nm: Sequence[float] = (1.0, 1.0, 1.0),
    mass_kg: float = 1.0,
    rotor_positions_m: Sequence[Sequence[float]] = (),
) -> Gains:
    """The five PIDs' gains for the vehicle (see the module for the rule).

    Parameters
    ----------
    inertia_kg_m2
        Jxx, Jyy, Jzz (kg m^2), or ``None``: estimated from ``mass_kg`` and
        ``rotor_positions_m`` (:func:`estimated_inertia`).
    authority_nm
        Torque authority at hover per axis (N m, > 0; the smaller direction).
    motor_time_constant_s
        First-order lag of the rotors (s); ``None`` or 0: :data:`DEFAULT_MOTOR_TIME_CONSTANT_S`.
    bandwidth_hz
        Targets (roll/pitch, yaw) in Hz; ``None`` keeps the default rule.
    torque_per_unit_nm
        N m per unit torque command at hover, per axis: 1 for the physical mixer; the gains
        are divided by it.
    mass_kg, rotor_positions_m
        For the inertia estimate only.

    Raises
    ------
    DesignError
        A target the motor lag does not allow (the message gives the highest), or an inertia,
        authority or torque unit that is not a positive number.

    Examples
    --------
    >>> g = design_gains([0.015, 0.015, 0.028], [2.29, 2.29, 0.24], 0.03)
    >>> roll = g.loop("PID_ROLL_ANG")
    >>> round(roll.bandwidth_hz, 2), round(roll.p, 2), round(roll.d, 3)
    (1.32, 2.51, 0.476)
    """
    assumed_lag = not motor_time_constant_s
    motor_lag = DEFAULT_MOTOR_TIME_CONSTANT_S if assumed_lag else float(motor_time_constant_s)  # type: ignore[arg-type]
    if not (math.isfinite(motor_lag) and motor_lag > 0.0):
        raise DesignError(f"motor_time_constant_s: expected a time >= 0 s, got {motor_lag!r}")
    lag = motor_lag + LOOP_DELAY_S
    estimated = inertia_kg_m2 is None
    inertia = (
        estimated_inertia(mass_kg, rotor_positions_m)
        if inertia_kg_m2 is None
        else tuple(float(x) for x in inertia_kg_m2)
    )
    for name, values in (
        ("inertia_kg_m2", inertia),
        ("torque authority", tuple(authority_nm)),
        ("torque per unit command", tuple(torque_per_unit_nm)),
    ):
        if len(values) != 3 or not all(math.isfinite(v) and v > 0.0 for v in values):
            raise DesignError(
                f"gains: {name}: expected three positive numbers (roll, pitch, yaw), got "
                f"{', '.join(f'{v:g}' for v in values)}"
            )
    auth = tuple(float(a) for a in authority_nm)
    unit = tuple(float(u) for u in torque_per_unit_nm)
    zeta = DAMPING

    omega_rp = _target(bandwidth_hz[0], lag, zeta, True, "roll/pitch")
    omega_yaw = _target(bandwidth_hz[1], lag, zeta, False, "yaw")
    capped: list[str] = []
    if bandwidth_hz[0] is None:
        for k in (0, 1):
            limit = auth[k] / REFERENCE_ANGLE_RAD
            omega_k = _cap(_p_of(inertia[k], lag, zeta, True), limit, omega_rp)
            if omega_k < omega_rp:
                capped.append(f"{_AXES[k]} by its authority ({auth[k]:.3g} N m)")
                omega_rp = omega_k
    if bandwidth_hz[1] is None:
        limit = auth[2] / REFERENCE_YAW_RATE_RAD_S
        omega_k = _cap(_p_of(inertia[2], lag, zeta, False), limit, omega_yaw)
        if omega_k < omega_yaw:
            capped.append(f"yaw by its authority ({auth[2]:.3g} N m)")
            omega_yaw = omega_k

    loops: list[LoopGains] = []
    boosts: list[float] = []
    for k, axis in enumerate(_AXES[:2]):
        prefix = axis.upper()
        p, i, d, a = _angle_gains(inertia[k], lag, omega_rp, zeta)
        boost = 1.0
        if bandwidth_hz[0] is None:
            boost = loop_gain_boost(inertia[k], motor_lag, p, i, d, auth[k] / REFERENCE_ANGLE_RAD)
            p, i, d = boost * p, boost * i, boost * d
            boosts.append(boost)
        loops.append(
            _loop(
                f"PID_{prefix}_ANG",
                "angle",
                axis,
                p,
                i,
                d,
                omega_rp,
                zeta,
                a,
                inertia[k],
                motor_lag,
                unit[k],
                boost,
            )
        )
        p, i, a = _rate_gains(inertia[k], lag, omega_rp, zeta)
        loops.append(
            _loop(
                f"PID_{prefix}_RATE",
                "rate",
                axis,
                p,
                i,
                0.0,
                omega_rp,
                zeta,
                a,
                inertia[k],
                motor_lag,
                unit[k],
            )
        )
    p, i, a = _rate_gains(inertia[2], lag, omega_yaw, zeta)
    loops.append(
        _loop(
            "PID_YAW_RATE",
            "rate",
            "yaw",
            p,
            i,
            0.0,
            omega_yaw,
            zeta,
            a,
            inertia[2],
            motor_lag,
            unit[2],
        )
    )
    how = _how(
        bandwidth_hz,
        (omega_rp / _TWO_PI, omega_yaw / _TWO_PI),
        motor_lag,
        assumed_lag,
        inertia,
        estimated,
        capped,
        unit,
        boosts,
    )
    return Gains(
        loops=tuple(loops),
        bandwidth_hz=(omega_rp / _TWO_PI, omega_yaw / _TWO_PI),
        asked_hz=bandwidth_hz,
        inertia_kg_m2=(inertia[0], inertia[1], inertia[2]),
        inertia_estimated=estimated,
        motor_time_constant_s=motor_lag,
        motor_time_constant_assumed=assumed_lag,
        authority_nm=(auth[0], auth[1], auth[2]),
        torque_per_unit_nm=(unit[0], unit[1], unit[2]),
        how=how,
    )


def _target(asked_hz: float | None, lag: float, zeta: float, angle: bool, label: str) -> float:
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


def _p_of(j: float, lag: float, zeta: float, angle: bool) -> Callable[[float], float]:
    """omega -> the P gain of the angle (or rate) loop of inertia ``j``."""

    def p(omega: float) -> float:
        if angle:
            return _angle_gains(j, lag, omega, zeta)[0]
        return _rate_gains(j, lag, omega, zeta)[0]

    return p


def _cap(f: Callable[[float], float], limit: float, omega: float) -> float:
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


def _loop(
    param: str,
    kind: str,
    axis: str,
    p: float,
    i: float,
    d: float,
    omega: float,
    zeta: float,
    fast: float,
    j: float,
    motor_lag: float,
    unit: float,
    boost: float = 1.0,
) -> LoopGains:
    fc, pm, gm = loop_margins(j, motor_lag, LOOP_DELAY_S, p, i, d, kind == "angle")
    return LoopGains(
        param=param,
        kind=kind,
        axis=axis,
        p=p / unit,
        i=i / unit,
        d=d / unit,
        bandwidth_hz=omega / _TWO_PI,
        damping=zeta,
        fast_pole_hz=fast / _TWO_PI,
        crossover_hz=fc,
        phase_margin_deg=pm,
        gain_margin_db=gm,
        boost=boost,
    )


def _how(
    asked: tuple[float | None, float | None],
    used_hz: tuple[float, float],
    motor_lag: float,
    assumed_lag: bool,
    inertia: Sequence[float],
    estimated: bool,
    capped: Sequence[str],
    unit: Sequence[float],
    boosts: Sequence[float] = (),
) -> tuple[str, ...]:
    lag = f"motor time constant {motor_lag:g} s" + (
        " (assumed: the airframe gives no motor_time_constant_s)" if assumed_lag else ""
    )
    j = ", ".join(f"{x:.4g}" for x in inertia)
    lines = [
        f"pole placement on J s^2 = torque with the motor lag ({lag}, + {LOOP_DELAY_S:g} s "
        f"loop delay) as a first-order lag; inertia {j} kg m^2"
        + (
            f" (estimated: {INERTIA_FACTOR:g} x mass x rotor distance^2; give inertia_kg_m2)"
            if estimated
            else ""
        ),
        f"dominant pole pair at the target bandwidth with damping {DAMPING:g}; angle loops: "
        f"integral pole at {INTEGRAL_RATIO:g} x the bandwidth; rate loops PI (D = 0)",
    ]
    for k, label in enumerate(("roll/pitch", "yaw")):
        if asked[k] is not None:
            lines.append(f"{label} target {used_hz[k]:.3g} Hz (asked for)")
        else:
            lines.append(
                f"{label} target {used_hz[k]:.3g} Hz: the default rule, fast pole at least "
                f"{FAST_POLE_RATIO:g} x the bandwidth"
            )
    if boosts:
        lines.append(
            "angle loops' gain (P, I, D together) then raised x"
            + " / x".join(f"{b:.3g}" for b in boosts)
            + f" (roll / pitch): the largest factor up to {MAX_LOOP_GAIN_BOOST:g} that keeps the "
            f"phase margin >= {MIN_PHASE_MARGIN_DEG:g} deg, the gain margin >= "
            f"{MIN_GAIN_MARGIN_DB:g} dB and the P torque for a {REFERENCE_ANGLE_RAD:g} rad step "
            "within the authority, for stiffness against a CG offset at lift-off"
        )
    if capped:
        lines.append(
            "lowered so that the P term's torque for a "
            f"{REFERENCE_ANGLE_RAD:g} rad / {REFERENCE_YAW_RATE_RAD_S:g} rad/s step fits the "
            f"authority at hover: {'; '.join(capped)}"
        )
    if any(u != 1.0 for u in unit):
        lines.append(
            "normalised mixer: gains divided by the torque one unit of command gives at hover ("
            + ", ".join(f"{u:.4g}" for u in unit)
            + " N m)"
        )
    return tuple(lines)


def report_lines(gains: Gains) -> list[str]:
    """The design report's section on the gains (text lines)."""
    unit = "N m" if all(u == 1.0 for u in gains.torque_per_unit_nm) else "command units"
    lines = [f"controller gains (written to the file; torque in {unit}):"]
    for loop in gains.loops:
        gm = "inf" if math.isinf(loop.gain_margin_db) else f"{loop.gain_margin_db:.3g} dB"
        lines.append(
            f"  {loop.param:<15} P {loop.p:<9.4g} I {loop.i:<9.4g} D {loop.d:<9.4g}"
            f" bandwidth {loop.bandwidth_hz:.3g} Hz"
            + (f" x{loop.boost:.3g} gain" if loop.boost != 1.0 else "")
            + f", crossover {loop.crossover_hz:.3g} Hz, phase margin {loop.phase_margin_deg:.0f}"
            f" deg, gain margin {gm}"
        )
    lines.extend(f"  {line}" for line in gains.how)
    lines.append(
        "  change the target with --bandwidth-hz ROLLPITCH[,YAW] (Hz), or any gain with "
        "--set PID_..._P=VALUE; docs/gains.md"
    )
    return lines


def gains_section(design: object) -> list[str]:
    """The design report's gains section: a blank line and :func:`report_lines` of
    ``design.gains``, or a line saying why the firmware defaults stay."""
    gains = getattr(design, "gains", None)
    if isinstance(gains, Gains):
        return ["", *report_lines(gains)]
    note = getattr(design, "gains_note", None)
    return ["", f"controller gains: {note}"] if note else []


def gains_json(design: object) -> dict[str, object] | None:
    """The design report's ``gains`` JSON entry (``None`` when the firmware defaults stay)."""
    gains = getattr(design, "gains", None)
    if not isinstance(gains, Gains):
        return None
    return {
        "bandwidth_hz": {"roll_pitch": gains.bandwidth_hz[0], "yaw": gains.bandwidth_hz[1]},
        "asked_hz": {"roll_pitch": gains.asked_hz[0], "yaw": gains.asked_hz[1]},
        "inertia_kg_m2": list(gains.inertia_kg_m2),
        "inertia_estimated": gains.inertia_estimated,
        "motor_time_constant_s": gains.motor_time_constant_s,
        "motor_time_constant_assumed": gains.motor_time_constant_assumed,
        "authority_nm": list(gains.authority_nm),
        "torque_per_unit_nm": list(gains.torque_per_unit_nm),
        "params": gains.params(),
        "loops": [
            {
                "param": loop.param,
                "kind": loop.kind,
                "axis": loop.axis,
                "bandwidth_hz": loop.bandwidth_hz,
                "damping": loop.damping,
                "fast_pole_hz": loop.fast_pole_hz,
                "crossover_hz": loop.crossover_hz,
                "phase_margin_deg": loop.phase_margin_deg,
                "gain_margin_db": None if math.isinf(loop.gain_margin_db) else loop.gain_margin_db,
            }
            for loop in gains.loops
        ],
        "how": list(gains.how),
    }
