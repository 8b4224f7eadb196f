"""The vehicle: one value for every command (analysis, allocation, design, check, sim, plot).

A :class:`Vehicle` says how the board's raw outputs become a wrench ``[Fx, Fy, Fz, Qx, Qy, Qz]``
on the vehicle and, when it comes from an airframe, what the simulator flies:

- the actuators: which output channels act, what type each is (motor or servo), the 6 x n
  effectiveness per unit of each actuator's value (motor: raw throttle, or rotor speed squared
  through a :class:`~flightmix.model.MotorModel`; servo: command in [-1, 1]), the bounds
  of those values (motors from :attr:`Vehicle.idle_throttle` to full throttle) and a mask of
  failed actuators (which then give nothing);
- what it flies in and with: its mass, the air density and the battery voltage;
- for the simulator (from an airframe): one row per rotor and one per servo surface in the
  columns of :mod:`flightmix.model._actuator_tables` (which the physics kernel reads), the
  inertia, drag, servo dynamics, aerodynamics, gravity and ground effect.

Built from an airframe (:func:`vehicle_of_airframe`: its physics) or from a mixer table
(:func:`vehicle_of_table`: a canned table's stored effectiveness, or the pseudo-inverse of a
custom matrix). The builders that need the firmware's mixer return this type from the layers
that may use it: :func:`flightmix.analysis.vehicle_of_mixer` (a parameter set) and
:func:`flightmix.sim.sim_vehicle` (an airframe checked for flight). Pure: numpy only; a
table is anything with ``id``, ``output_types``, ``matrix`` and ``effectiveness`` attributes
(:class:`flightmix.MixerTable`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import ArgumentTypeError, MixerError
from flightmix.model import _actuator_tables as tb
from flightmix.model._airframe import AERO_COEFFICIENTS, Airframe, Propeller, effectiveness
from flightmix.model._constants import DEFAULT_AIR_DENSITY, GRAVITY
from flightmix.model._effectiveness import thrust_torque_rows
from flightmix.model._motor import MotorModel, RotorModel

__all__ = [
    "MOTOR",
    "SERVO",
    "TableLike",
    "Vehicle",
    "actuator_columns",
    "table_effectiveness",
    "vehicle_of_airframe",
    "vehicle_of_table",
]

#: Output type codes as stored in ``PRI_MIXER_OUT_i`` (equal to ``OutputType.SERVO``/``MOTOR``).
SERVO = 1
MOTOR = 2
#: Canned mixers whose stored table is already the applied matrix (fixed wings, ids 9 and 10).
FIXED_WING_TABLE_IDS = frozenset({9, 10})


class TableLike(Protocol):
    """What :func:`vehicle_of_table` reads of a mixer table (:class:`flightmix.MixerTable`)."""

    @property
    def id(self) -> int: ...
    @property
    def output_types(self) -> Sequence[int]: ...
    @property
    def matrix(self) -> NDArray[np.float32]: ...
    @property
    def effectiveness(self) -> NDArray[np.float32] | None: ...


def _no_rotors() -> NDArray[np.float64]:
    return np.zeros((0, tb.N_ROTOR_COLS))


def _no_surfaces() -> NDArray[np.float64]:
    return np.zeros((0, tb.N_SURF_COLS))


@dataclass(frozen=True, eq=False)
class Vehicle:
    """A vehicle: how the board's raw outputs act on it, and what the simulator flies.

    Attributes
    ----------
    columns
        The output channels that act (motors and servos), one per actuator.
    kinds
        Their output types (:data:`MOTOR` or :data:`SERVO`, e.g. ``OutputType`` members).
    effectiveness
        6 x n: wrench (Fx, Fy, Fz, Qx, Qy, Qz) per unit of each actuator's value (motor:
        raw throttle, or rotor speed squared with a motor model; servo: command in [-1, 1]).
    motor_model
        For ``USE_MOTOR_PARAM = 1`` mixers and airframes: raw -> speed squared; else ``None``.
    torque_units, force_units
        ``"N m"`` / ``"N"``, or ``"normalised"`` for mixers in throttle units.
    failed
        (n,) bool: actuators that have failed (give no force or torque whatever the output).
    name
        For reports (the airframe's name, the canned mixer's, the file's).
    mass_kg
        The mass (kg), when known (an airframe).
    rho
        Air density the vehicle flies in and its mixer mixes with (kg/m^3).
    battery_v
        Battery voltage (V): an airframe's full battery; ``None``: the board's BATT_VOLT_MAX.
    idle_throttle
        Raw throttle the motors idle at (the lower end of their range, :meth:`motor_bounds`):
        MOTOR_IDLE_THR when armed motors spin (ARM_SPIN_MOTORS = 1), else 0.
    rotors : float64 (n_rotors, actuator_tables.N_ROTOR_COLS)
        For the simulator: one row per rotor, columns ``actuator_tables.R_*`` (empty when the
        vehicle was not built from an airframe).
    surfaces : float64 (n_surfaces, actuator_tables.N_SURF_COLS)
        For the simulator: one row per servo surface, columns ``actuator_tables.S_*``.
    inertia_kg_m2 : float64 (3, 3) or None
        The inertia tensor; ``None``: not known (the simulator needs it).
    battery_resistance_ohm, drag_area_m2, servo_time_constant_s, servo_rate_per_s
        As in the airframe.
    rotor_labels, surface_labels
        Names for reports.
    aero : float64 (4 + len(AERO_COEFFICIENTS),) or None
        Wing area (m^2), span (m), chord (m), ``pi e AR``, then the coefficients of
        :data:`flightmix.model.AERO_COEFFICIENTS`; ``None``: no aerodynamics.
    gravity_m_s2, induced_drag_s_per_m, ground_effect_n
        As in the airframe: gravity (m/s^2), rotor induced drag (N per N of thrust per m/s),
        ground-effect polynomial ``g0..g4`` (N; zeros: none). The coefficient floor is in the
        rotor table (``R_KT_FLOOR``, ``R_KQ_FLOOR``).
    """

    columns: tuple[int, ...]
    kinds: tuple[int, ...]
    effectiveness: NDArray[np.float64]
    motor_model: MotorModel | None = None
    torque_units: str = "normalised"
    force_units: str = "normalised"
    failed: tuple[bool, ...] = field(default=())
    name: str = "vehicle"
    mass_kg: float | None = None
    rho: float = DEFAULT_AIR_DENSITY
    battery_v: float | None = None
    idle_throttle: float = 0.0
    rotors: NDArray[np.float64] = field(default_factory=_no_rotors)
    surfaces: NDArray[np.float64] = field(default_factory=_no_surfaces)
    inertia_kg_m2: NDArray[np.float64] | None = None
    battery_resistance_ohm: float = 0.0
    drag_area_m2: float = 0.0
    servo_time_constant_s: float = 0.0
    servo_rate_per_s: float = 0.0
    rotor_labels: tuple[str, ...] = ()
    surface_labels: tuple[str, ...] = ()
    aero: NDArray[np.float64] | None = None
    gravity_m_s2: float = GRAVITY
    induced_drag_s_per_m: float = 0.0
    ground_effect_n: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        n = len(self.columns)
        if len(self.kinds) != n or self.effectiveness.shape != (6, n):
            raise MixerError(
                f"a vehicle has one kind and one effectiveness column per actuator: {n} "
                f"columns, {len(self.kinds)} kinds, effectiveness {self.effectiveness.shape}"
            )
        if not self.failed:
            object.__setattr__(self, "failed", (False,) * n)
        elif len(self.failed) != n:
            raise MixerError(
                f"failed: expected {n} flags (one per actuator), got {len(self.failed)}"
            )

    # -- queries --------------------------------------------------------------------------------
    @property
    def n_actuators(self) -> int:
        """Number of actuators (columns)."""
        return len(self.columns)

    @property
    def is_motor(self) -> NDArray[np.bool_]:
        """(n,) True for the motor columns."""
        return np.array([k == MOTOR for k in self.kinds], dtype=bool)

    @property
    def n_rotors(self) -> int:
        """Number of rotors in the simulator's rotor table."""
        return int(self.rotors.shape[0])

    @property
    def n_surfaces(self) -> int:
        """Number of servo surfaces in the simulator's surface table."""
        return int(self.surfaces.shape[0])

    def with_failed(self, channels: Sequence[int]) -> Vehicle:
        """This vehicle with the actuators on output ``channels`` failed (and the others not).

        Raises
        ------
        MixerError
            A channel is not one of :attr:`columns`.
        """
        unknown = [c for c in channels if c not in self.columns]
        if unknown:
            raise MixerError(f"outputs {unknown} drive no actuator (actuators: {self.columns})")
        return replace(self, failed=tuple(c in channels for c in self.columns))

    def active_effectiveness(self) -> NDArray[np.float64]:
        """:attr:`effectiveness` with the columns of failed actuators zeroed (6, n)."""
        e = self.effectiveness.copy()
        e[:, np.array(self.failed, dtype=bool)] = 0.0
        return e

    def bounds(self, idle: float = 0.0) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The range of each actuator's value, (lower (n,), upper (n,)): a motor's raw throttle
        in ``[idle, 1]`` (rotor speed squared through the motor model when there is one), a
        servo's command in ``[-1, 1]``; a failed actuator's range is ``[0, 0]``."""
        motors = self.is_motor
        n = self.n_actuators
        lower = np.full(n, -1.0)
        upper = np.ones(n)
        if motors.any():
            raw = np.zeros((2, n))
            raw[0, motors] = idle
            raw[1, motors] = 1.0
            values = self._values(raw)
            lower[motors] = values[0, motors]
            upper[motors] = values[1, motors]
        failed = np.array(self.failed, dtype=bool)
        lower[failed] = 0.0
        upper[failed] = 0.0
        return lower, upper

    # -- the motors alone (the allocation strategies and the authority analysis) ---------------
    @property
    def motors(self) -> tuple[int, ...]:
        """Indices of the motor actuators among :attr:`columns`."""
        return tuple(i for i, k in enumerate(self.kinds) if k == MOTOR)

    @property
    def motor_columns(self) -> tuple[int, ...]:
        """The board outputs of the motors."""
        return tuple(self.columns[i] for i in self.motors)

    @property
    def motor_effectiveness(self) -> NDArray[np.float64]:
        """(6, n_motors): the wrench per unit of each motor's value (the intact vehicle)."""
        out: NDArray[np.float64] = np.asarray(self.effectiveness, dtype=np.float64)[
            :, list(self.motors)
        ]
        return out

    def motor_bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The motors' ranges (n_motors,) of the intact vehicle: raw throttle
        ``[idle_throttle, 1]``, or the rotor speed squared between those throttles through the
        motor model."""
        n = len(self.motors)
        idle = self.idle_throttle
        if self.motor_model is None:
            return np.full(n, idle), np.ones(n)
        lower = self.motor_model.omega_squared(np.full((1, n), idle))[0]
        upper = self.motor_model.omega_squared(np.ones((1, n)))[0]
        return lower, upper

    @property
    def max_fz(self) -> float:
        """The collective command of every motor at full output (negative: upwards)."""
        lower, upper = self.motor_bounds()
        w = thrust_torque_rows(self.motor_effectiveness)
        return float(np.sum(np.minimum(w[0] * upper, w[0] * lower)))

    # -- outputs to wrench ----------------------------------------------------------------------
    def _values(self, vals: NDArray[np.float64]) -> NDArray[np.float64]:
        motors = self.is_motor
        out = vals.copy()
        out[:, ~motors] = 2.0 * vals[:, ~motors] - 1.0
        if self.motor_model is not None and motors.any():
            out[:, motors] = self.motor_model.omega_squared(vals[:, motors])
        return out

    def actuator_values(self, raw: NDArray[np.floating]) -> NDArray[np.float64]:
        """Actuator values (N, n) from raw board outputs (N, 14)."""
        return self._values(np.asarray(raw, dtype=np.float64)[:, list(self.columns)])

    def wrench(self, raw: NDArray[np.floating]) -> NDArray[np.float64]:
        """The wrench (N, 6) the vehicle gets from raw board outputs (N, 14); failed actuators
        give nothing."""
        e = self.active_effectiveness() if any(self.failed) else self.effectiveness
        w: NDArray[np.float64] = self.actuator_values(raw) @ e.T
        return w

    # -- variants -------------------------------------------------------------------------------
    def varied(
        self,
        *,
        mass_scale: float = 1.0,
        inertia_scale: float = 1.0,
        cg_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
        thrust_scale: NDArray[np.float64] | None = None,
    ) -> Vehicle:
        """A variant for the simulator (Monte-Carlo): scaled mass and inertia, the CG moved by
        ``cg_offset_m`` (rotor positions move the other way), per-rotor thrust gains scaled (in
        the rotor table)."""
        rot = self.rotors.copy()
        rot[:, tb.R_POS : tb.R_POS + 3] -= np.asarray(cg_offset_m)
        if thrust_scale is not None:
            for col in (tb.R_KT, tb.R_KT1, tb.R_KT2, tb.R_KT_FLOOR):
                rot[:, col] *= thrust_scale
        mass = None if self.mass_kg is None else self.mass_kg * mass_scale
        inertia = None if self.inertia_kg_m2 is None else self.inertia_kg_m2 * inertia_scale
        return replace(self, rotors=rot, mass_kg=mass, inertia_kg_m2=inertia)


def actuator_columns(table: TableLike) -> list[int]:
    """Outputs of ``table`` the mixer drives as actuators (motors and servos), in order."""
    return [i for i, t in enumerate(table.output_types) if t in (MOTOR, SERVO)]


def table_effectiveness(table: TableLike, columns: Sequence[int]) -> NDArray[np.float64]:
    """The 6 x n effectiveness the mixer was made for: the wrench per unit of each output.

    For a canned multirotor this is the firmware's stored table (rows Fx..Qz); otherwise the
    pseudo-inverse of the mixing matrix restricted to ``columns`` (the matrix is input x output,
    so the outputs are ``matrix[:6, columns].T @ u`` and the effectiveness is its pinv).
    """
    cols = list(columns)
    if not cols:
        return np.zeros((6, 0))
    if table.effectiveness is not None and table.id not in FIXED_WING_TABLE_IDS:
        stored: NDArray[np.float64] = np.asarray(table.effectiveness, dtype=np.float64)
        return np.round(stored[:6, cols], 7)
    m = np.asarray(table.matrix, dtype=np.float64)[:6, cols]  # (6, n), input x output
    e = np.asarray(np.linalg.pinv(m.T), dtype=np.float64)
    e[np.abs(e) < 1e-9 * max(float(np.abs(e).max(initial=0.0)), 1e-300)] = 0.0
    return e


def vehicle_of_table(
    table: TableLike,
    *,
    reversed_rows: Sequence[int] = (),
    motor_model: MotorModel | None = None,
    name: str = "vehicle",
) -> Vehicle:
    """The vehicle a mixer table was made for (no airframe: no mass, nothing to simulate).

    Parameters
    ----------
    table
        The table (:class:`flightmix.MixerTable`).
    reversed_rows
        Wrench rows (3 Qx, 4 Qy, 5 Qz) to negate: a fixed wing's REV_AILERON, ... correct a
        servo that acts the other way.
    motor_model
        With ``USE_MOTOR_PARAM = 1``: raw throttle -> Omega^2 of the motors (inputs in N, N m).
    name
        For reports.

    >>> from flightmix import canned_mixer
    >>> v = vehicle_of_table(canned_mixer("quad_x"))
    >>> v.columns, v.effectiveness[5].tolist()  # the Qz row
    ((0, 1, 2, 3), [1.0, -1.0, 1.0, -1.0])
    """
    cols = actuator_columns(table)
    e = table_effectiveness(table, cols).copy()
    for row in reversed_rows:
        e[row] *= -1.0
    kinds = tuple(table.output_types[c] for c in cols)
    units = ("N m", "N") if motor_model is not None else ("normalised", "normalised")
    return Vehicle(tuple(cols), kinds, e, motor_model, *units, name=name)


def vehicle_of_airframe(airframe: Airframe, *, rho: float | None = None) -> Vehicle:
    """The physical vehicle of an airframe: its effectiveness (per rotor speed squared and per
    unit servo command), each rotor's own motor and propeller at its battery voltage, its mass,
    and the tables the simulator flies.

    Parameters
    ----------
    airframe
        The airframe (not validated here: :meth:`Airframe.checked` first where it may be raw).
    rho
        Air density the vehicle flies in (kg/m^3); default the airframe's ``air_density``.
    """
    if not isinstance(airframe, Airframe):
        raise ArgumentTypeError(f"airframe: expected an Airframe, got {type(airframe).__name__}")
    af = airframe if rho is None else replace(airframe, air_density=float(rho))
    air = af.air_density
    model = None
    if af.rotors:
        rotor_models = [
            RotorModel.of(af.rotor_propeller(i), af.rotor_motor(i), air)
            for i in range(len(af.rotors))
        ]
        model = MotorModel.of(rotor_models, af.battery_max_v)
    kinds = (MOTOR,) * len(af.rotors) + (SERVO,) * len(af.surfaces)
    return Vehicle(
        tuple(af.outputs()),
        kinds,
        effectiveness(af),
        model,
        "N m",
        "N",
        name=af.name,
        mass_kg=af.mass_kg,
        rho=air,
        battery_v=af.battery_max_v,
        rotors=_rotor_table(af),
        surfaces=_surface_table(af),
        inertia_kg_m2=(
            None if af.inertia_kg_m2 is None else np.array(af.inertia_kg_m2, dtype=np.float64)
        ),
        battery_resistance_ohm=af.battery_resistance_ohm,
        drag_area_m2=af.body_drag_area_m2,
        servo_time_constant_s=af.servo_time_constant_s,
        servo_rate_per_s=af.servo_rate_per_s,
        rotor_labels=tuple(r.name or f"rotor{i}" for i, r in enumerate(af.rotors)),
        surface_labels=tuple(s.name for s in af.surfaces),
        aero=_aero_vector(af),
        gravity_m_s2=af.gravity_m_s2,
        induced_drag_s_per_m=af.induced_drag_s_per_m,
        ground_effect_n=af.ground_effect_n or (0.0, 0.0, 0.0, 0.0, 0.0),
    )


def _rotor_table(af: Airframe) -> NDArray[np.float64]:
    """The rotor table (n, N_ROTOR_COLS) of ``af`` in its air."""
    air = af.air_density
    rot = np.zeros((len(af.rotors), tb.N_ROTOR_COLS))
    for i, r in enumerate(af.rotors):
        prop = _sim_propeller(af.rotor_propeller(i))
        motor = af.rotor_motor(i)
        a, b, c = RotorModel.of(prop, motor, air).coefficients()
        r_over_kv = motor.resistance_ohm / motor.kv_v_s_per_rad
        d = prop.diameter_m
        if prop.ct_poly is not None:
            rot[i, tb.R_KT1] = air * d**3 * prop.ct_poly[1] / (2.0 * math.pi)
            rot[i, tb.R_KT2] = air * d**2 * prop.ct_poly[2]
        if prop.cq_poly is not None:
            rot[i, tb.R_KQ1] = air * d**4 * prop.cq_poly[1] / (2.0 * math.pi)
            rot[i, tb.R_KQ2] = air * d**3 * prop.cq_poly[2]
            rot[i, tb.R_B1] = r_over_kv * rot[i, tb.R_KQ1]
            rot[i, tb.R_C2] = r_over_kv * rot[i, tb.R_KQ2]
        rot[i, tb.R_POS : tb.R_POS + 3] = r.position_m
        rot[i, tb.R_AXIS : tb.R_AXIS + 3] = r.axis
        rot[i, tb.R_SPIN] = r.spin_sign
        rot[i, tb.R_KT] = prop.thrust_gain(air)
        rot[i, tb.R_KQ] = prop.torque_gain(air)
        floor = af.propeller_coefficient_floor
        if floor > 0.0 and (prop.ct_poly is not None or prop.cq_poly is not None):
            rot[i, tb.R_KT_FLOOR] = floor * air * d**4 / (4.0 * math.pi**2)
            rot[i, tb.R_KQ_FLOOR] = floor * air * d**5 / (4.0 * math.pi**2)
        rot[i, tb.R_A] = a
        rot[i, tb.R_B] = b
        rot[i, tb.R_C] = c
        rot[i, tb.R_RES] = motor.resistance_ohm
        rot[i, tb.R_TAU] = af.motor_time_constant_s
        rot[i, tb.R_OUT] = r.output
    return rot


def _surface_table(af: Airframe) -> NDArray[np.float64]:
    """The surface table (m, N_SURF_COLS) of ``af``: a surface that is an aerodynamic control
    acts through the aerodynamic coefficients only, the others by their torque and force."""
    surf = np.zeros((len(af.surfaces), tb.N_SURF_COLS))
    controls = {c.surface: c.rad_per_unit for c in af.aero.controls} if af.aero else {}
    for j, s in enumerate(af.surfaces):
        surf[j, tb.S_OUT] = s.output
        if s.name in controls:
            surf[j, tb.S_DEFL : tb.S_DEFL + 3] = controls[s.name]
        else:
            surf[j, tb.S_TORQUE : tb.S_TORQUE + 3] = s.torque_per_unit
            surf[j, tb.S_FORCE : tb.S_FORCE + 3] = s.force_per_unit
    return surf


def _aero_vector(af: Airframe) -> NDArray[np.float64] | None:
    """Wing area, span, chord, ``pi e AR`` and the aerodynamic coefficients; ``None``: none."""
    if af.aero is None:
        return None
    w = af.aero
    aspect = w.wing_span_m**2 / w.wing_area_m2
    return np.array(
        [w.wing_area_m2, w.wing_span_m, w.wing_chord_m, math.pi * w.oswald_efficiency * aspect]
        + [float(getattr(w, name)) for name in AERO_COEFFICIENTS]
    )


def _sim_propeller(prop: Propeller) -> Propeller:
    """``prop`` with the static terms of its advance-ratio polynomials (when given) as its
    ``ct`` and ``cq``: the propeller the simulator flies."""
    return replace(
        prop,
        ct=prop.ct if prop.ct_poly is None else prop.ct_poly[0],
        cq=prop.cq if prop.cq_poly is None else prop.cq_poly[0],
    )
