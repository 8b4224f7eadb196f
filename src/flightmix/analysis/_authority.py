"""Torque authority: the roll, pitch and yaw torques a mixer delivers exactly at hover thrust.

Computed here once (:func:`authority`, result :class:`Authority`), for every command:
``flightmix plot --authority`` draws it, ``flightmix authority`` reports it (with the
attainable set beside it, :mod:`flightmix.analysis._allocation`) and ``flightmix design``
reports it for the mixer it designs (``flightmix.design._design.design_authority``), so that they
print the same figures for the same vehicle. A design mixes as Python while numba is not
loaded (``python_while_cold``: the kernel's own code, the same bits), so that it does not load
or compile numba for a few thousand rows.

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

Which actuator holds a limit (:attr:`Authority.axis_limited_by`): the first one, in output
order, that moved from hover to the limit and stays where it is when twice the limit is
commanded: clamped at idle or full throttle, a servo at its end, or the highest motor when
saturation scaling sets in. When several reach their ends together (a symmetric vehicle), the
first is named.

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
from collections.abc import Callable, Sequence
from contextlib import nullcontext
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from flightmix import jit
from flightmix.errors import AuthorityError
from flightmix.firmware import CUSTOM_MIXER_ID, Mixer, OutputType
from flightmix.model import (
    DEFAULT_AIR_DENSITY,
    TORQUE_AXIS_NAMES,
    MotorModel,
    RotorModel,
    Vehicle,
    vehicle_of_table,
)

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
    "MotorModel",
    "authority",
    "axis_limit_text",
    "hover_command",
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
        One :class:`AuthorityPlane` per entry of :data:`PLANES` (none when computed with
        ``directions=0``, the axes only).
    axis_limits
        (3, 2): largest delivered torque along ``-axis`` and ``+axis`` for roll, pitch, yaw.
    feasible
        Whether hover itself is delivered (else every limit is 0).
    hover_wrench
        The wrench (Fx..Qz) the vehicle gets at hover with no torque command; torques are
        counted from it (an idling pusher, for one, makes thrust and a drag torque).
    tolerance
        The absolute torque tolerance used (float32 rounding).
    axis_limited_by
        (3, 2) like ``axis_limits``: the output channel that holds each limit, the first
        actuator the firmware clamps there (at its idle or full throttle, a servo at its end;
        the highest motor when saturation scaling sets in); ``None`` where none does (a yaw
        cut, a zero limit).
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
    axis_limited_by: tuple[tuple[int | None, int | None], ...] = ((None, None),) * 3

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
    python_while_cold: bool = False,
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
        Directions swept per plane (at least 4); 0: no planes, the limits along the axes only.
    python_while_cold
        While numba is not loaded, mix as Python through the kernel's own code (the same bits:
        :func:`flightmix.jit.interpreted_while_cold`) instead of loading numba: about 0.2 s
        for ``directions=4``, against 0.5 to 0.9 s to load numba and seconds to compile the
        batch mixer when its cache lacks it (``flightmix design``). A command that has loaded
        numba mixes compiled either way.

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
    with jit.interpreted_while_cold() if python_while_cold else nullcontext():
        return _authority(mixer, vehicle, hover, hover_note, directions)


def _authority(
    mixer: Mixer, vehicle: Vehicle, hover: float | None, hover_note: str | None, directions: int
) -> Authority:
    """:func:`authority` (its arguments)."""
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
    k = max(int(directions), 4) if directions else 0
    angles, all_dirs = _directions(k)
    axis_dirs = all_dirs[len(PLANES) * k :]

    floor = _torque_floor(mixer, vehicle, axis, hover)

    def raw_of(cmd: NDArray[np.float64]) -> NDArray[np.float32]:
        return mixer.mix_batch(cmd, override=_PRIMARY, rho=rho, battery_voltage=battery_v).raw

    def wrench_of(cmd: NDArray[np.float64]) -> NDArray[np.float64]:
        return vehicle.wrench(raw_of(cmd))

    # What hover itself makes: the thrust, and any offset the outputs cannot avoid (an idling
    # pusher's thrust and drag torque, say). Torques are counted from there.
    raw_hover = raw_of(_commands(np.zeros((1, 3)), np.zeros(1), axis, hover))
    base = vehicle.wrench(raw_hover)[0]
    force_tol = RTOL * abs(hover) + floor

    def delivered(s: NDArray[np.float64]) -> NDArray[np.bool_]:
        cmd = _commands(all_dirs, s, axis, hover)
        change = wrench_of(cmd) - base
        torque_err = np.abs(change[:, 3:6] - cmd[:, 3:6]).max(axis=1)
        force_err = np.abs(change[:, 0:3]).max(axis=1)
        ok: NDArray[np.bool_] = (torque_err <= RTOL * s + floor) & (force_err <= force_tol)
        return ok

    feasible = bool(abs(base[axis] - hover) <= force_tol)
    limit = _limits(delivered, all_dirs.shape[0], floor) if feasible else np.zeros(len(all_dirs))
    # What the firmware delivers for twice the limit.
    raw_saturated = raw_of(_commands(all_dirs, SATURATION_FACTOR * limit, axis, hover))
    w = vehicle.wrench(raw_saturated) - base
    on_axes = slice(len(PLANES) * k, None)
    raw_limit = raw_of(_commands(axis_dirs, limit[on_axes], axis, hover))
    held = _limiting_outputs(vehicle, raw_hover[0], raw_limit, raw_saturated[on_axes])
    planes = []
    for p, (i, j) in enumerate(PLANES if k else ()):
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
        ((held[0], held[1]), (held[2], held[3]), (held[4], held[5])),
    )


def _directions(k: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``k`` angles swept per plane (rad) and the unit torque directions (3 k + 6, 3):
    each plane of :data:`PLANES` in turn, then the axes for the limits table (-roll, +roll,
    -pitch, +pitch, -yaw, +yaw)."""
    angles = np.linspace(0.0, 2 * math.pi, k, endpoint=False)
    dirs = np.zeros((len(PLANES) * k + 6, 3))
    for p, (i, j) in enumerate(PLANES):
        dirs[p * k : (p + 1) * k, i] = np.cos(angles)
        dirs[p * k : (p + 1) * k, j] = np.sin(angles)
    for a in range(3):
        dirs[len(PLANES) * k + 2 * a, a] = -1.0
        dirs[len(PLANES) * k + 2 * a + 1, a] = 1.0
    return angles, dirs


def _limits(
    delivered: Callable[[NDArray[np.float64]], NDArray[np.bool_]], n: int, floor: float
) -> NDArray[np.float64]:
    """The largest magnitude ``delivered`` accepts in each of ``n`` directions: grown by 4
    from ``16 floor`` until refused, then bisected; 0 below ``4 floor`` (rounding, not
    authority)."""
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
    limit: NDArray[np.float64] = np.where(lo > 4 * floor, lo, 0.0)
    return limit


def _limiting_outputs(
    vehicle: Vehicle,
    raw_hover: NDArray[np.float32],
    raw_limit: NDArray[np.float32],
    raw_beyond: NDArray[np.float32],
) -> list[int | None]:
    """For each limit, the output channel the firmware holds there: the first actuator that
    moved from hover (``raw_hover``, (14,)) to the limit (``raw_limit``, (K, 14)) and stays
    put beyond it (``raw_beyond``: the outputs for :data:`SATURATION_FACTOR` times the limit),
    clamped or scaled back to its end; ``None`` if none is."""
    cols = [c for c, dead in zip(vehicle.columns, vehicle.failed, strict=True) if not dead]
    out: list[int | None] = []
    for at, beyond in zip(raw_limit, raw_beyond, strict=True):
        found = None
        for c in cols:
            moved = abs(float(at[c]) - float(raw_hover[c]))
            if moved > 1e-6 and abs(float(beyond[c]) - float(at[c])) <= 1e-3 * moved:
                found = c
                break
        out.append(found)
    return out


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
