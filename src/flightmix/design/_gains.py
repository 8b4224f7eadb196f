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
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flightmix.design._pole_placement import (
    DAMPING,
    DEFAULT_MOTOR_TIME_CONSTANT_S,
    FAST_POLE_RATIO,
    INERTIA_FACTOR,
    INTEGRAL_RATIO,
    LOOP_DELAY_S,
    MAX_LOOP_GAIN_BOOST,
    MIN_GAIN_MARGIN_DB,
    MIN_PHASE_MARGIN_DEG,
    REFERENCE_ANGLE_RAD,
    REFERENCE_YAW_RATE_RAD_S,
    angle_gains,
    capped_omega,
    loop_gain_boost,
    loop_margins,
    p_gain_of,
    parse_bandwidth,
    rate_gains,
    target_omega,
)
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
    checked = (inertia_kg_m2, authority_nm, motor_time_constant_s, torque_per_unit_nm)
    plant = _plant_of(*checked, mass_kg, rotor_positions_m)
    omega_rp, omega_yaw, capped = _targets(plant, bandwidth_hz)
    default_rp = bandwidth_hz[0] is None
    roll, roll_boost = _axis_loops(plant, 0, omega_rp, default_rp)
    pitch, pitch_boost = _axis_loops(plant, 1, omega_rp, default_rp)
    boosts = [roll_boost, pitch_boost] if default_rp else []
    yaw = _loop("PID_YAW_RATE", "rate", plant, 2, *_rate_pi(plant, 2, omega_yaw), omega_yaw)
    used_hz = (omega_rp / _TWO_PI, omega_yaw / _TWO_PI)
    how = _how(bandwidth_hz, used_hz, plant, capped, boosts)
    inertia, auth, unit = plant.inertia_kg_m2, plant.authority_nm, plant.torque_per_unit_nm
    return Gains(
        loops=(*roll, *pitch, yaw),
        bandwidth_hz=used_hz,
        asked_hz=bandwidth_hz,
        inertia_kg_m2=(inertia[0], inertia[1], inertia[2]),
        inertia_estimated=plant.inertia_estimated,
        motor_time_constant_s=plant.motor_lag_s,
        motor_time_constant_assumed=plant.lag_assumed,
        authority_nm=(auth[0], auth[1], auth[2]),
        torque_per_unit_nm=(unit[0], unit[1], unit[2]),
        how=how,
    )


@dataclass(frozen=True)
class _Plant:
    """The vehicle as the gains see it, checked.

    Attributes
    ----------
    motor_lag_s
        The motor time constant used (s); ``lag_assumed`` when the airframe gave none.
    lag_s
        ``motor_lag_s`` plus :data:`LOOP_DELAY_S` (s): the lag the poles are placed with.
    inertia_kg_m2
        Jxx, Jyy, Jzz (kg m^2); ``inertia_estimated`` when estimated from the rotors.
    authority_nm
        Torque authority at hover per axis (N m).
    torque_per_unit_nm
        N m per unit of torque command per axis.
    """

    motor_lag_s: float
    lag_assumed: bool
    lag_s: float
    inertia_kg_m2: tuple[float, ...]
    inertia_estimated: bool
    authority_nm: tuple[float, ...]
    torque_per_unit_nm: tuple[float, ...]


def _plant_of(
    inertia_kg_m2: Sequence[float] | None,
    authority_nm: Sequence[float],
    motor_time_constant_s: float | None,
    torque_per_unit_nm: Sequence[float],
    mass_kg: float,
    rotor_positions_m: Sequence[Sequence[float]],
) -> _Plant:
    """The inputs of :func:`design_gains` checked, with the motor lag and the inertia filled in.

    Raises
    ------
    DesignError
        A motor lag, inertia, authority or torque unit that is not a positive number.
    """
    assumed_lag = not motor_time_constant_s
    motor_lag = DEFAULT_MOTOR_TIME_CONSTANT_S if assumed_lag else float(motor_time_constant_s)  # type: ignore[arg-type]
    if not (math.isfinite(motor_lag) and motor_lag > 0.0):
        raise DesignError(f"motor_time_constant_s: expected a time >= 0 s, got {motor_lag!r}")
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
    return _Plant(
        motor_lag_s=motor_lag,
        lag_assumed=assumed_lag,
        lag_s=motor_lag + LOOP_DELAY_S,
        inertia_kg_m2=tuple(inertia),
        inertia_estimated=inertia_kg_m2 is None,
        authority_nm=tuple(float(a) for a in authority_nm),
        torque_per_unit_nm=tuple(float(u) for u in torque_per_unit_nm),
    )


def _targets(
    plant: _Plant, bandwidth_hz: tuple[float | None, float | None]
) -> tuple[float, float, list[str]]:
    """The roll/pitch and yaw targets (rad/s), and the axes whose authority lowered them.

    A target asked for is kept (or refused, :func:`target_omega`); the default rule's is lowered
    until the P torque for the reference step fits the authority of each axis.
    """
    lag, auth, inertia = plant.lag_s, plant.authority_nm, plant.inertia_kg_m2
    omega_rp = target_omega(bandwidth_hz[0], lag, DAMPING, True, "roll/pitch")
    omega_yaw = target_omega(bandwidth_hz[1], lag, DAMPING, False, "yaw")
    capped: list[str] = []
    if bandwidth_hz[0] is None:
        for k in (0, 1):
            limit = auth[k] / REFERENCE_ANGLE_RAD
            omega_k = capped_omega(p_gain_of(inertia[k], lag, DAMPING, True), limit, omega_rp)
            if omega_k < omega_rp:
                capped.append(f"{_AXES[k]} by its authority ({auth[k]:.3g} N m)")
                omega_rp = omega_k
    if bandwidth_hz[1] is None:
        limit = auth[2] / REFERENCE_YAW_RATE_RAD_S
        omega_k = capped_omega(p_gain_of(inertia[2], lag, DAMPING, False), limit, omega_yaw)
        if omega_k < omega_yaw:
            capped.append(f"yaw by its authority ({auth[2]:.3g} N m)")
            omega_yaw = omega_k
    return omega_rp, omega_yaw, capped


def _rate_pi(plant: _Plant, k: int, omega: float) -> tuple[float, float, float, float]:
    """(P, I, D = 0, fast pole rad/s) of the rate loop of axis ``k`` for the target ``omega``."""
    p, i, fast = rate_gains(plant.inertia_kg_m2[k], plant.lag_s, omega, DAMPING)
    return p, i, 0.0, fast


def _axis_loops(
    plant: _Plant, k: int, omega: float, boosted: bool
) -> tuple[tuple[LoopGains, LoopGains], float]:
    """The angle and rate loops of roll (``k`` 0) or pitch (1) for the target ``omega``
    (rad/s), and the angle loop's boost (raised by :func:`loop_gain_boost` if ``boosted``)."""
    axis = _AXES[k]
    prefix = axis.upper()
    p, i, d, fast = angle_gains(plant.inertia_kg_m2[k], plant.lag_s, omega, DAMPING)
    boost = 1.0
    if boosted:
        limit = plant.authority_nm[k] / REFERENCE_ANGLE_RAD
        boost = loop_gain_boost(plant.inertia_kg_m2[k], plant.motor_lag_s, p, i, d, limit)
        p, i, d = boost * p, boost * i, boost * d
    angle = _loop(f"PID_{prefix}_ANG", "angle", plant, k, p, i, d, fast, omega, boost)
    rate = _loop(f"PID_{prefix}_RATE", "rate", plant, k, *_rate_pi(plant, k, omega), omega)
    return (angle, rate), boost


def _loop(
    param: str,
    kind: str,
    plant: _Plant,
    k: int,
    p: float,
    i: float,
    d: float,
    fast: float,
    omega: float,
    boost: float = 1.0,
) -> LoopGains:
    """The loop ``param`` of axis ``k`` with its gains (N m units), fast pole and target
    (rad/s), its margins, and the gains in the mixer's torque unit."""
    j, unit = plant.inertia_kg_m2[k], plant.torque_per_unit_nm[k]
    fc, pm, gm = loop_margins(j, plant.motor_lag_s, LOOP_DELAY_S, p, i, d, kind == "angle")
    return LoopGains(
        param=param,
        kind=kind,
        axis=_AXES[k],
        p=p / unit,
        i=i / unit,
        d=d / unit,
        bandwidth_hz=omega / _TWO_PI,
        damping=DAMPING,
        fast_pole_hz=fast / _TWO_PI,
        crossover_hz=fc,
        phase_margin_deg=pm,
        gain_margin_db=gm,
        boost=boost,
    )


def _how(
    asked: tuple[float | None, float | None],
    used_hz: tuple[float, float],
    plant: _Plant,
    capped: Sequence[str],
    boosts: Sequence[float] = (),
) -> tuple[str, ...]:
    """The lines of :attr:`Gains.how`: the rule, the targets used (Hz) and why."""
    motor_lag, assumed_lag = plant.motor_lag_s, plant.lag_assumed
    inertia, estimated, unit = (
        plant.inertia_kg_m2,
        plant.inertia_estimated,
        plant.torque_per_unit_nm,
    )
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
