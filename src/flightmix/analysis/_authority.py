"""Torque authority: the roll, pitch and yaw torques a mixer delivers exactly at hover thrust.

Computed here once (:func:`authority`, result :class:`Authority`); ``flightmix plot
--authority`` draws it and ``flightmix authority`` reports it (with the attainable set beside
it, :mod:`flightmix.analysis._allocation`); ``flightmix design`` reports the same figures for
the mixer it designs (:func:`axis_authority`: the same definition in closed form along the
designed mixer's columns, without running the firmware; a test holds the two equal).

What "authority" means
----------------------
The torque about one axis (roll Qx, pitch Qy, yaw Qz, each sign) that the vehicle's *firmware
mixer* delivers exactly, counted from hover:

- held fixed: the thrust command (the hover thrust below), the other two torques (commanded 0),
  and every force the vehicle gets (unchanged from hover within the tolerance);
- at the hover thrust: an airframe's weight ``m g`` (or the thrust a command names,
  ``flightmix authority --thrust-*``); without an airframe, the command at which the motors
  average :data:`HOVER_THROTTLE` raw throttle;
- within the firmware's limits: motors between ``MOTOR_IDLE_THR`` (when armed motors spin,
  ``ARM_SPIN_MOTORS = 1``; else 0) and full throttle, servos within ``[-1, 1]``; a command the
  firmware would scale down or clamp (saturation, yaw cut) is not delivered.

This is the figure a user means: what the vehicle can do in flight with the mixer on its board.
The *attainable set* (:func:`flightmix.analysis.torque_slice`) is larger for any
vehicle with more motors than controlled axes: it is what the best possible allocation could
reach with the same motors. A hexacopter X at its weight, say: the pseudo-inverse moves each
rotor in proportion to its arm, so the two side rotors (largest roll arm) reach full throttle
and idle first, at +-3.24 N m of roll, while the four others still have room; an optimal
allocator goes on with those, to +-4.86 N m. ``flightmix authority`` prints both, labelled.

How it is computed
------------------
The firmware-equivalent mixer (:meth:`flightmix.Mixer.mix_batch`, the primary mixer) is given
the command "hover thrust plus a torque of magnitude s in direction d", for many directions d in
each of the three coordinate planes (roll-pitch, roll-yaw, pitch-yaw). What the vehicle then
gets is computed from the board's raw outputs, *after* everything the firmware does to them
(saturation scaling by ``1 / max |motor|``, clamping to ``[MOTOR_IDLE_THR, 1]`` or ``[0, 1]``,
servo clamping to ``[-1, 1]``, the yaw cut at low throttle), through the
:class:`~flightmix.model.Vehicle` it acts on: the effectiveness matrix the mixer was
made for (a canned table, the pseudo-inverse of a custom matrix, or the airframe's physics)
and, for ``USE_MOTOR_PARAM = 1``, the motor model run backwards (raw throttle -> battery volts
-> rotor speed squared).

A command is *delivered* when the wrench changes from the hover wrench (what the vehicle gets
for the hover command alone) by exactly the commanded torque: every torque component within
``RTOL * s`` (plus a tiny floor for float32 rounding), and the thrust and the other forces
unchanged within ``RTOL * |hover|``. (The hover wrench is normally the hover thrust alone; an
idling pusher adds its thrust and drag torque, which the plot reports.) Hover is *feasible* when
the hover command's thrust is delivered. Along each direction the delivered commands form an
interval ``[0, limit]`` (the outputs are affine in s and the bounds are fixed), found by
bisection. The boundary ``limit(d) * d`` is the edge of the reachable set in that plane.
The *saturated* curve is the torque (change from hover) the vehicle gets instead when the
command is twice the limit: the firmware scales or clamps, the torque falls short of the
command (and may leak into other axes, not drawn) and the thrust changes.

Accuracy: a limit is the last delivered point of the bisection, so it is generous by about the
tolerance (a few 1e-5 relative), far below the three figures the plot prints.

Worked example, quad X (canned mixer 2) at ``Fz = -0.5``: the stored table has Qx row
``-0.7071 -0.7071 +0.7071 +0.7071``, so the applied matrix (its pseudo-inverse, transposed)
gives motor ``i`` the output ``0.5 + Qx * (-/+)0.35356`` (``1 / (4 * 0.7071)``). Armed with
``ARM_SPIN_MOTORS = 1`` the motors are clamped to ``[MOTOR_IDLE_THR, 1] = [0.1, 1]``, and the
saturation (``1 / max |motor|``) starts above 1; the low motors reach the idle floor first, at
``Qx = 0.4 / 0.35356 = 1.1314`` (the high ones would reach 1 only at 1.414). Beyond that the
clamp changes the thrust and the torque falls short, so the roll limit is 1.131 either way (and
pitch the same; yaw ``0.4 / 0.25 = 1.6``). Asked for twice the limit, the firmware scales the
high motors back to 1 and clamps the low ones at 0.1: roll ``0.7071 * (2 - 0.2) = 1.27`` with
the thrust up from 0.5 to 0.55.

Hover thrust: with an airframe, its weight (``mass_kg * 9.80665`` N, as ``Fz = -m g``).
Otherwise the collective command at which the motors average 0.5 throttle (raw output), found
by bisection on the throttle input (``RC_F_AXIS``): ``Fz = -0.5`` for the canned quads; for a
fixed wing the throttle (``Fx``) at which the motor sits at 0.5 ("cruise").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import AuthorityError
from flightmix.firmware import CUSTOM_MIXER_ID, Mixer, OutputType
from flightmix.model import (
    DEFAULT_AIR_DENSITY,
    TORQUE_AXIS_NAMES,
    WRENCH_AXES,
    Airframe,
    MotorModel,
    RotorModel,
    Vehicle,
    effectiveness,
    vehicle_of_table,
)
from flightmix.params import SCHEMA

#: Mean motor output (raw throttle) that defines hover for a mixer without an airframe.
HOVER_THROTTLE = 0.5
#: A command is delivered when the wrench is within this fraction of the command.
RTOL = 1e-5
#: The saturated curve is what the firmware delivers for this multiple of the limit.
SATURATION_FACTOR = 2.0
#: The three planes drawn: (first axis, second axis) with 0 roll Qx, 1 pitch Qy, 2 yaw Qz.
PLANES: tuple[tuple[int, int], ...] = ((0, 1), (0, 2), (1, 2))
#: Names of the torque axes.
AXIS_NAMES = TORQUE_AXIS_NAMES

__all__ = [
    "AXIS_NAMES",
    "PLANES",
    "SATURATION_FACTOR",
    "Authority",
    "AuthorityError",
    "AuthorityPlane",
    "AxisAuthority",
    "MotorModel",
    "authority",
    "authority_range",
    "axis_authority",
    "axis_limit_text",
    "hover_command",
    "idle_command",
    "limit_text",
    "throttle_axis",
    "vehicle_of_mixer",
]


#: Use the primary mixer's rows (as with any RC override, or no offboard stream).
_PRIMARY = 0x3


def vehicle_of_mixer(
    mixer: Mixer,
    *,
    name: str = "parameters",
    rho: float = DEFAULT_AIR_DENSITY,
    battery_v: float | None = None,
) -> Vehicle:
    """The vehicle a mixer was made for (no airframe known), flying in air of density ``rho``
    (kg/m^3) on a battery of ``battery_v`` (V; ``None``: BATT_VOLT_MAX), called ``name``.

    The effectiveness is :func:`flightmix.model.table_effectiveness` of the primary
    table; with ``FIXED_WING = 1`` the rows of reversed channels (REV_AILERON, ...) are negated,
    since a reversal corrects a servo that acts the other way. With ``USE_MOTOR_PARAM = 1`` the
    motors are modelled with the board's MOTOR_* and PROP_* parameters.

    Raises
    ------
    AuthorityError
        The primary mixer is invalid, or canned with ``USE_MOTOR_PARAM = 1`` (quirk 4: the
        firmware never loads the motor constants then).
    """
    table = mixer.primary
    if table is None:
        raise AuthorityError("the primary mixer is invalid: no outputs, no authority")
    p = mixer.params
    fixed = p.int_value("FIXED_WING") != 0
    reversed_rows = []
    if fixed:
        for row, name in ((3, "REV_AILERON"), (4, "REV_ELEVATOR"), (5, "REV_RUDDER")):
            if p.int_value(name):
                reversed_rows.append(row)
    physical = p.int_value("USE_MOTOR_PARAM") != 0 and not fixed
    if physical and table.id != CUSTOM_MIXER_ID:
        raise AuthorityError(
            f"USE_MOTOR_PARAM = 1 with the canned mixer {table.name}: the board never loads the "
            "motor constants (undefined behaviour), there is no authority to show"
        )
    model = None
    if physical:
        n_motors = sum(1 for t in table.output_types if t == OutputType.MOTOR)
        battery = p.float_value("BATT_VOLT_MAX") if battery_v is None else battery_v
        one = RotorModel.from_params(p, rho)
        model = MotorModel.of([one] * n_motors, battery)
    vehicle = vehicle_of_table(table, reversed_rows=reversed_rows, motor_model=model, name=name)
    return replace(vehicle, rho=rho, battery_v=battery_v)


@dataclass(frozen=True, eq=False)
class AuthorityPlane:
    """The reachable torques in one plane of torque space.

    Attributes
    ----------
    axes
        The two torque axes (0 roll Qx, 1 pitch Qy, 2 yaw Qz); the third is commanded 0.
    angles
        Directions swept (rad), ``(cos, sin)`` along ``axes``.
    limit
        Largest torque magnitude delivered exactly in each direction.
    boundary
        ``limit * (cos, sin)``: the edge of the reachable set (K, 2).
    saturated
        In-plane torque delivered when commanding ``SATURATION_FACTOR * limit`` (K, 2).
    saturated_thrust
        Thrust delivered with that command (along the throttle axis, signed as the command).
    """

    axes: tuple[int, int]
    angles: NDArray[np.float64]
    limit: NDArray[np.float64]
    boundary: NDArray[np.float64]
    saturated: NDArray[np.float64]
    saturated_thrust: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Authority:
    """The torque authority of a vehicle: where its firmware mixer can go in torque at hover
    thrust, delivered exactly (definition: the module docstring, "What authority means").

    Attributes
    ----------
    throttle_axis
        Mixer input carrying the thrust command (``RC_F_AXIS``: 2 for Fz, 0 for Fx).
    hover
        The thrust command used (mixer input units: normalised or N).
    hover_note
        How it was chosen, for titles.
    torque_units
        ``normalised`` or ``N m``.
    planes
        One :class:`AuthorityPlane` per entry of :data:`PLANES`.
    axis_limits
        (3, 2): largest delivered torque along ``-axis`` and ``+axis`` for roll, pitch, yaw.
    feasible
        Whether hover itself is delivered (else every limit is 0).
    hover_wrench
        The wrench (Fx..Qz) the vehicle gets at hover with no torque command; torques are
        counted from it (an idling pusher, for one, makes thrust and a drag torque).
    tolerance
        The absolute torque tolerance used (float32 rounding).
    """

    throttle_axis: int
    hover: float
    hover_note: str
    torque_units: str
    planes: tuple[AuthorityPlane, ...]
    axis_limits: NDArray[np.float64]
    feasible: bool
    hover_wrench: tuple[float, ...] = (0.0,) * 6
    tolerance: float = 0.0

    @property
    def hover_torque_offset(self) -> tuple[float, float, float] | None:
        """The torque made at hover without being asked for, if more than rounding."""
        q = self.hover_wrench[3:6]
        if max(abs(x) for x in q) <= 100 * self.tolerance:
            return None
        return (q[0], q[1], q[2])


def throttle_axis(mixer: Mixer) -> int:
    """The mixer input the firmware treats as throttle (``RC_F_AXIS``; anything else is Fz)."""
    axis = mixer.params.int_value("RC_F_AXIS")
    return axis if axis in (0, 1, 2) else 2


def hover_command(
    mixer: Mixer, *, rho: float = DEFAULT_AIR_DENSITY, battery_v: float | None = None
) -> float:
    """The thrust command at which the motors average :data:`HOVER_THROTTLE` (raw output).

    Found by bisection on the throttle input (:func:`throttle_axis`), in the direction that
    raises the motors. Returns 0.0 when there is no motor or the motors cannot get there.

    >>> hover_command(Mixer({"PRIMARY_MIXER": 2}))
    -0.5
    """
    table = mixer.primary
    if table is None:
        return 0.0
    motors = [i for i, t in enumerate(table.output_types) if t == OutputType.MOTOR]
    if not motors:
        return 0.0
    axis = throttle_axis(mixer)
    gain = float(np.sum(mixer.applied_matrix(_PRIMARY)[axis, motors]))
    if gain == 0.0:
        return 0.0
    sign = 1.0 if gain > 0 else -1.0

    def mean_output(t: float) -> float:
        u = np.zeros((1, 6))
        u[0, axis] = sign * t
        raw = mixer.mix_batch(u, override=_PRIMARY, rho=rho, battery_voltage=battery_v).raw
        return float(raw[0, motors].mean())

    lo, hi = 0.0, 1.0 / abs(gain) if abs(gain) > 0 else 1.0
    for _ in range(200):
        if mean_output(hi) >= HOVER_THROTTLE:
            break
        lo, hi = hi, hi * 2.0
    else:
        return 0.0
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mean_output(mid) >= HOVER_THROTTLE:
            hi = mid
        else:
            lo = mid
    value = sign * hi
    # Snap to a short decimal when one is as good (Fz = -0.5, not -0.50000001).
    for digits in range(1, 8):
        r = round(value, digits)
        if abs(mean_output(abs(r)) - HOVER_THROTTLE) < 1e-6:
            return r
    return value


def authority(
    mixer: Mixer,
    vehicle: Vehicle,
    *,
    hover: float | None = None,
    hover_note: str | None = None,
    directions: int = 180,
) -> Authority:
    """The torques ``mixer`` delivers exactly at hover thrust, in each plane of :data:`PLANES`.

    Parameters
    ----------
    mixer
        The firmware-equivalent mixer (its primary rows are used).
    vehicle
        How the outputs act on the vehicle (:func:`vehicle_of_mixer`,
        :func:`flightmix.model.vehicle_of_airframe`); the mixer mixes with its air
        density and battery voltage (``rho``, ``battery_v``).
    hover
        The thrust command (on :func:`throttle_axis`); default :func:`hover_command`.
    hover_note
        How ``hover`` was chosen, for titles; default describes :func:`hover_command`.
    directions
        Directions swept per plane.

    Returns
    -------
    Authority
        The boundaries, the saturated curves and the limits along each axis.

    Examples
    --------
    >>> m = Mixer({"PRIMARY_MIXER": 2})  # quad X: motors 0.5 +- 0.3536 roll, floor 0.1 (idle)
    >>> a = authority(m, vehicle_of_mixer(m), directions=8)
    >>> a.hover, [round(float(x), 3) for x in a.axis_limits[0]]
    (-0.5, [1.131, 1.131])
    """
    axis = throttle_axis(mixer)
    rho, battery_v = vehicle.rho, vehicle.battery_v
    if hover is None:
        hover = hover_command(mixer, rho=rho, battery_v=battery_v)
        if hover_note is None:
            name = ("Fx", "Fy", "Fz")[axis]
            unit = " N" if vehicle.force_units == "N" else ""
            hover_note = (
                f"{name} = {hover:.4g}{unit}: motor outputs average {HOVER_THROTTLE:g}"
                if hover
                else "no throttle motor: zero thrust"
            )
    note = hover_note or f"{('Fx', 'Fy', 'Fz')[axis]} = {hover:.4g}"
    k = max(int(directions), 4)
    angles = np.linspace(0.0, 2 * math.pi, k, endpoint=False)
    dirs = np.zeros((len(PLANES) * k, 3))
    for p, (i, j) in enumerate(PLANES):
        dirs[p * k : (p + 1) * k, i] = np.cos(angles)
        dirs[p * k : (p + 1) * k, j] = np.sin(angles)
    # Axis directions for the limits table: -roll, +roll, -pitch, ...
    axis_dirs = np.zeros((6, 3))
    for a in range(3):
        axis_dirs[2 * a, a] = -1.0
        axis_dirs[2 * a + 1, a] = 1.0
    all_dirs = np.vstack([dirs, axis_dirs])

    floor = _torque_floor(mixer, vehicle, axis, hover)

    def wrench_of(cmd: NDArray[np.float64]) -> NDArray[np.float64]:
        raw = mixer.mix_batch(cmd, override=_PRIMARY, rho=rho, battery_voltage=battery_v).raw
        return vehicle.wrench(raw)

    # What hover itself makes: the thrust, and any offset the outputs cannot avoid (an idling
    # pusher's thrust and drag torque, say). Torques are counted from there.
    base = wrench_of(_commands(np.zeros((1, 3)), np.zeros(1), axis, hover))[0]
    force_tol = RTOL * abs(hover) + floor

    def delivered(s: NDArray[np.float64]) -> NDArray[np.bool_]:
        cmd = _commands(all_dirs, s, axis, hover)
        change = wrench_of(cmd) - base
        torque_err = np.abs(change[:, 3:6] - cmd[:, 3:6]).max(axis=1)
        force_err = np.abs(change[:, 0:3]).max(axis=1)
        ok: NDArray[np.bool_] = (torque_err <= RTOL * s + floor) & (force_err <= force_tol)
        return ok

    n = all_dirs.shape[0]
    feasible = bool(abs(base[axis] - hover) <= force_tol)
    limit = np.zeros(n)
    if feasible:
        lo = np.zeros(n)
        hi = np.full(n, max(floor, 1e-9) * 16)
        grow = delivered(hi)
        for _ in range(80):
            if not grow.any():
                break
            lo = np.where(grow, hi, lo)
            hi = np.where(grow, hi * 4.0, hi)
            grow = grow & delivered(hi)
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            ok = delivered(mid)
            lo = np.where(ok, mid, lo)
            hi = np.where(ok, hi, mid)
        limit = np.where(lo > 4 * floor, lo, 0.0)  # below that: rounding, not authority
    # What the firmware delivers for twice the limit.
    w = wrench_of(_commands(all_dirs, SATURATION_FACTOR * limit, axis, hover)) - base
    planes = []
    for p, (i, j) in enumerate(PLANES):
        sl = slice(p * k, (p + 1) * k)
        lim = limit[sl]
        planes.append(
            AuthorityPlane(
                (i, j),
                angles,
                lim,
                np.column_stack([lim * np.cos(angles), lim * np.sin(angles)]),
                np.column_stack([w[sl, 3 + i], w[sl, 3 + j]]),
                w[sl, axis] + base[axis],
            )
        )
    return Authority(
        axis,
        float(hover),
        note,
        vehicle.torque_units,
        tuple(planes),
        limit[len(PLANES) * k :].reshape(3, 2),
        feasible,
        tuple(float(x) for x in base),
        floor,
    )


def _commands(
    dirs: NDArray[np.float64], s: NDArray[np.float64], axis: int, hover: float
) -> NDArray[np.float64]:
    """Commands (N, 6): thrust ``hover`` on ``axis`` plus torque ``s * dirs``."""
    cmd = np.zeros((dirs.shape[0], 6))
    cmd[:, axis] = hover
    cmd[:, 3:6] = dirs * np.broadcast_to(s, (dirs.shape[0],))[:, None]
    return cmd


def _torque_floor(mixer: Mixer, vehicle: Vehicle, axis: int, hover: float) -> float:
    """An absolute tolerance for float32 rounding: 1e-5 of the torque one actuator makes at
    hover (or of its largest torque gain when nothing moves)."""
    cmd = np.zeros((1, 6))
    cmd[0, axis] = hover
    raw = mixer.mix_batch(
        cmd, override=_PRIMARY, rho=vehicle.rho, battery_voltage=vehicle.battery_v
    ).raw
    vals = np.abs(vehicle.actuator_values(raw))[0]
    is_motor = np.array([t == OutputType.MOTOR for t in vehicle.kinds], dtype=bool)
    gains = np.abs(vehicle.effectiveness[3:6]).max(axis=0, initial=0.0)
    per = gains * np.where(is_motor, vals, 1.0)
    ref = float(per.max(initial=0.0)) or float(gains.max(initial=0.0)) or 1.0
    return 1e-5 * ref


def limit_text(negative: float, positive: float, sep: str = " / ") -> str:
    """The limits along one torque axis: ``-1.13 / +1.13``, three significant figures; a zero
    limit is ``0`` and two are ``none``.

    >>> limit_text(1.13139, 1.13139), limit_text(0.0, 2.0), limit_text(0.0, 0.0)
    ('-1.13 / +1.13', '0 / +2', 'none')
    """
    texts = [f"{abs(float(v)):.3g}" for v in (negative, positive)]
    zero = [float(t) == 0.0 for t in texts]
    if all(zero):
        return "none"
    return sep.join(
        "0" if z else f"{sign}{t}" for t, z, sign in zip(texts, zero, "-+", strict=True)
    )


def axis_limit_text(a: Authority, names: Sequence[str] = AXIS_NAMES) -> list[str]:
    """``roll Qx: -1.13 .. +1.13`` lines for the limits along each axis (see
    :func:`limit_text`)."""
    return [
        f"{names[i]}: {limit_text(a.axis_limits[i, 0], a.axis_limits[i, 1], ' .. ')}"
        for i in range(3)
    ]


# -- the design's authority: along the mixer's columns, until an actuator leaves its range ---------
@dataclass(frozen=True)
class AxisAuthority:
    """The torque the airframe can add about one axis (N m) before an actuator leaves its range
    (a motor below idle or above full throttle, a servo beyond +-1); ``None`` for an axis it does
    not control. ``limits`` names the actuator that runs out first on each side.

    The design's view of :class:`Authority` (the same definition, module docstring): along
    the designed mixer's column for that axis, so the figures equal ``Authority.axis_limits``
    of the same mixer at the same hover thrust."""

    axis: str
    negative_nm: float | None
    positive_nm: float | None
    limits: tuple[str | None, str | None]


def authority_range(
    hover: NDArray[np.float64],
    direction: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> tuple[float, float, int | None, int | None]:
    """How far ``hover + t * direction`` stays within ``[lower, upper]`` (all shape (n,)).

    Returns ``(t_min <= 0, t_max >= 0, index limiting t_min, index limiting t_max)``; the
    indices are ``None`` when nothing limits that side. Both are 0 if ``hover`` is outside.
    """
    if np.any(hover < lower - 1e-9 * np.abs(lower)) or np.any(hover > upper + 1e-9 * upper):
        return 0.0, 0.0, None, None
    t_max, t_min = math.inf, -math.inf
    i_max: int | None = None
    i_min: int | None = None
    for j, d in enumerate(direction):
        if d == 0.0:
            continue
        hi = (upper[j] - hover[j]) / d
        lo = (lower[j] - hover[j]) / d
        if d < 0.0:
            hi, lo = lo, hi
        if hi < t_max:
            t_max, i_max = float(hi), j
        if lo > t_min:
            t_min, i_min = float(lo), j
    return max(t_min, -math.inf), t_max, i_min, i_max


def idle_command(af: Airframe, normalised: bool, idle: float) -> float:
    """The mixer output (Omega^2 or throttle) at which the idle throttle starts to hold."""
    if normalised:
        return idle
    omega = RotorModel.of(af.propeller, af.motor, af.air_density).omega(idle * af.battery_max_v)
    return omega * omega


def axis_authority(
    af: Airframe,
    controlled: Sequence[str],
    mixer: NDArray[np.float64],
    x0: NDArray[np.float64] | None,
    normalised: bool,
) -> tuple[tuple[AxisAuthority, ...], str, str | None]:
    """How far each torque axis can go from ``x0`` along a designed mixer's columns before an
    actuator leaves its range, and which actuator limits each side.

    Parameters
    ----------
    af
        The (checked) airframe.
    controlled
        The wrench axes the mixer controls (others get ``None`` limits).
    mixer
        The designed mixer (n, 6): actuator command per unit of each wrench input.
    x0
        The actuator commands (n,) at hover, or ``None`` (then the zero command).
    normalised
        Commands in throttle units (else Omega^2 for rotors).

    Returns
    -------
    (tuple of AxisAuthority, str, str or None)
        Qx, Qy, Qz; where it was taken (``hover``); a note about idling rotors.
    """
    n_r = len(af.rotors)
    n = af.n_actuators
    idle = float(SCHEMA["MOTOR_IDLE_THR"].default)
    lower = np.full(n, -1.0)
    upper = np.ones(n)
    if normalised:
        top = 1.0
    else:
        omega = RotorModel.of(af.propeller, af.motor, af.air_density).omega(af.battery_max_v)
        top = omega * omega
    upper[:n_r] = top
    active = np.ones(n, dtype=bool)
    note = None
    if x0 is None:
        at = "zero command (no hover)"
        x0 = np.zeros(n)
        lower[:n_r] = 0.0
    else:
        at = "hover"
        lower[:n_r] = idle_command(af, normalised, idle)
        top = float(np.abs(x0[:n_r]).max()) if n_r else 0.0
        idling = [j for j in range(n_r) if abs(float(x0[j])) <= 1e-9 * top]
        if idling:
            active[idling] = False
            lower[idling] = np.minimum(lower[idling], x0[idling])
            names = ", ".join(af.actuator_labels()[j] for j in idling)
            note = f"{names} idling at hover, not counted"
    labels = af.actuator_labels()
    b = effectiveness(af)
    out = []
    for k in (3, 4, 5):
        axis = WRENCH_AXES[k]
        if axis not in controlled:
            out.append(AxisAuthority(axis, None, None, (None, None)))
            continue
        direction = np.where(active, mixer[:, k], 0.0)
        lo, hi, i_lo, i_hi = authority_range(x0, direction, lower, upper)
        # The torque the motors really give at the limits (the normalised form assumes thrust
        # proportional to throttle; the physical form is exact).
        base = _command_wrench(af, b, x0, normalised)[k]
        torque = [
            float(_command_wrench(af, b, x0 + t * direction, normalised)[k] - base)
            if math.isfinite(t)
            else None
            for t in (lo, hi)
        ]
        out.append(
            AxisAuthority(
                axis,
                torque[0],
                torque[1],
                (None if i_lo is None else labels[i_lo], None if i_hi is None else labels[i_hi]),
            )
        )
    return tuple(out), at, note


def _command_wrench(
    af: Airframe, b: NDArray[np.float64], command: NDArray[np.float64], normalised: bool
) -> NDArray[np.float64]:
    """Wrench (6,) of mixer outputs ``command`` (n,): throttle (normalised) or Omega^2
    (physical, through the firmware's shared motor model to a voltage) for rotors, each rotor
    then turning at its own motor's speed for that voltage; deflection for servos."""
    rho, volts = af.air_density, af.battery_max_v
    x = np.array(command, dtype=np.float64)
    for i in range(len(af.rotors)):
        if normalised:
            v = float(x[i]) * volts
        else:
            v = RotorModel.of(af.propeller, af.motor, rho).voltage(math.sqrt(max(x[i], 0.0)))
        omega = RotorModel.of(af.rotor_propeller(i), af.rotor_motor(i), rho).omega(v)
        x[i] = omega * omega
    result: NDArray[np.float64] = b @ x
    return result
