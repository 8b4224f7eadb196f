"""The airframe model: rotors, control surfaces, propellers, motors, battery, air, mass.

Conventions: body frame NED (x forward, y right, z down), positions in metres from the centre of
gravity. A rotor's ``axis`` is the unit vector along which its thrust pushes the vehicle:
``(0, 0, -1)`` is straight up. Spin is stated as seen from above, that is looking at the rotor
from the side its thrust points to: a ``"CCW"`` rotor turns counter-clockwise seen from there,
its angular velocity points along ``axis``, and its drag torque on the vehicle points along
``-axis`` (for an upright rotor: +Qz, nose-right, as in the canned tables). A pusher or puller
propeller whose thrust points forward is seen from in front.

ROSflight's convenience script (roscopter ``compute_multirotor_mixing_matrix.py``) writes the
drag torque as ``+C_Q ... d e``: its ``d = -1`` is our ``"CCW"`` and ``d = +1`` our ``"CW"`` (its
comment calls them the other way round, judging the spin from below).

The parts are in :mod:`flightmix.model._airframe_parts`, the validation in
:mod:`flightmix.model._airframe_checks`, the plain-data form in
:mod:`flightmix.model._airframe_plain`; their names are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import AirframeError as AirframeError  # re-exported (old import path)
from flightmix.errors import located
from flightmix.model import _airframe_checks as checks
from flightmix.model._airframe_checks import UNIT_TOLERANCE as UNIT_TOLERANCE
from flightmix.model._airframe_parts import AERO_COEFFICIENTS as AERO_COEFFICIENTS
from flightmix.model._airframe_parts import Aero as Aero
from flightmix.model._airframe_parts import AeroControl as AeroControl
from flightmix.model._airframe_parts import Motor as Motor
from flightmix.model._airframe_parts import Propeller as Propeller
from flightmix.model._airframe_parts import Rotor as Rotor
from flightmix.model._airframe_parts import Spin as Spin
from flightmix.model._airframe_parts import Surface as Surface
from flightmix.model._airframe_parts import Vector as Vector
from flightmix.model._airframe_plain import FORMAT_VERSION as FORMAT_VERSION
from flightmix.model._airframe_plain import from_plain, to_plain
from flightmix.model._constants import DEFAULT_AIR_DENSITY, GRAVITY
from flightmix.params import N_MIXER_OUTPUTS


def field_line(lines: Mapping[str, int], path: str) -> int | None:
    """The line of field ``path`` in ``lines``, else of the nearest field that contains it.

    Parameters
    ----------
    lines
        Field path -> line, as in :attr:`Airframe.lines`.
    path
        A field path such as ``"rotors[2].axis[1]"``; it falls back to ``"rotors[2].axis"``,
        ``"rotors[2]"`` and ``"rotors"``.

    Returns
    -------
    int or None
        The line, or ``None`` when neither the field nor any field containing it has one.

    Examples
    --------
    >>> field_line({"rotors": 7, "rotors[2]": 9}, "rotors[2].axis[1]")
    9
    >>> field_line({"rotors": 7}, "mass_kg") is None
    True
    """
    probe = path
    while probe:
        if probe in lines:
            return lines[probe]
        cut = max(probe.rfind("."), probe.rfind("["))
        probe = probe[:cut] if cut > 0 else ""
    return None


def field_name(names: Mapping[str, str], path: str) -> str:
    """Field ``path`` as the file names it: the longest leading part of ``path`` found in
    ``names`` replaced by the file's name for it (roscopter's ``motor_orientations[2]`` for
    ``rotors[2].axis``), else ``path`` itself.

    Parameters
    ----------
    names
        Field path -> the file's name for it, as in :attr:`Airframe.names`.
    path
        A field path such as ``"rotors[2].axis[1]"``.

    Returns
    -------
    str
        The name to show in a message.

    Examples
    --------
    >>> field_name({"rotors[2].axis": "motor_orientations[2]"}, "rotors[2].axis[1]")
    'motor_orientations[2][1]'
    >>> field_name({}, "mass_kg")
    'mass_kg'
    """
    probe = path
    while probe:
        if probe in names:
            return names[probe] + path[len(probe) :]
        cut = max(probe.rfind("."), probe.rfind("["))
        probe = probe[:cut] if cut > 0 else ""
    return path


@dataclass(frozen=True)
class Airframe:
    """A vehicle as the mixer sees it.

    Attributes
    ----------
    name
        A label for reports and pictures.
    rotors, surfaces
        The actuators; each on its own output channel 0..9 (at most 10 in all).
    propeller, motor
        Shared by every rotor that does not name its own. These are the values written to the
        board (PROP_*, MOTOR_*): the firmware has one motor model for every motor.
    battery_max_v
        Full battery voltage (BATT_VOLT_MAX), V.
    air_density
        kg/m^3 the mixer is designed for.
    mass_kg
        Vehicle mass, kg (for hover figures).
    source
        The file it was read from, for messages.
    allow_uncontrolled
        Torque axes (``"Qx"``, ``"Qy"``, ``"Qz"``) the airframe may leave uncontrolled, e.g.
        ``("Qz",)`` for a flying wing without a rudder. Every other torque axis must be
        controlled, and at least one force axis.
    warnings
        Remarks made while reading or checking the airframe (not compared).
    lines
        Field path (``"rotors[2].spin"``) -> line in ``source``, for messages (not compared).
    names
        Field path (``"rotors[2].axis"``) -> the name ``source`` gives that field where it
        differs (roscopter's ``"motor_orientations[2]"``), for messages (not compared).
    inertia_kg_m2
        Inertia tensor about the CG in body axes (3 x 3, kg m^2), or ``None`` when not given
        (then the vehicle cannot be simulated).
    motor_time_constant_s, body_drag_area_m2, battery_resistance_ohm, servo_time_constant_s,
    servo_rate_per_s
        Simulation only (:mod:`flightmix.sim`): first-order lag of every rotor's speed (0 =
        instant), body drag ``C_D A`` (m^2; drag ``0.5 rho C_D A |v| v``, 0 = none), battery
        internal resistance (ohm, 0 = no sag), servo lag (s) and rate limit (full-range units
        of command per second).
    aero
        Fixed-wing aerodynamics for the simulator (:class:`Aero`), or ``None``: then a fixed
        wing is simulated in hover physics only.
    gravity_m_s2, induced_drag_s_per_m, ground_effect_n, propeller_coefficient_floor
        Simulation only, the terms of rosflight_sim's multirotor model (``docs/airframe-format.md``;
        the defaults leave them out): the gravity the simulator pulls with (m/s^2, default
        standard gravity 9.80665; rosflight_sim uses 9.81); the rotor induced drag ``k``
        (s/m, rosflight_sim ``CD_induced``): body force ``(-k T u_r, -k T v_r, 0)`` with ``T``
        the total rotor thrust (N) and ``u_r, v_r`` the body-axis airspeed (m/s); the ground
        effect polynomial ``(g0, g1, g2, g3, g4)`` (rosflight_sim ``ground_effect``): a force
        ``max(0, g0 h^4 + g1 h^3 + g2 h^2 + g3 h + g4)`` N along body ``-z`` at altitude ``h``
        (m), whatever the thrust (``None``: none); and the floor of the advance-ratio
        coefficients (rosflight_sim: 1e-4): a ``C_T(J)`` or ``C_Q(J)`` at or below 0 is replaced
        by it (0: no floor, the polynomials are extrapolated).
    """

    name: str
    rotors: tuple[Rotor, ...]
    surfaces: tuple[Surface, ...] = ()
    propeller: Propeller = field(default_factory=Propeller.firmware_default)
    motor: Motor = field(default_factory=Motor.firmware_default)
    battery_max_v: float = 25.0
    air_density: float = DEFAULT_AIR_DENSITY
    mass_kg: float = 1.0
    source: str | None = None
    allow_uncontrolled: tuple[str, ...] = ()
    warnings: tuple[str, ...] = field(default=(), compare=False)
    lines: Mapping[str, int] = field(default_factory=dict, compare=False, repr=False)
    names: Mapping[str, str] = field(default_factory=dict, compare=False, repr=False)
    inertia_kg_m2: tuple[Vector, Vector, Vector] | None = None
    motor_time_constant_s: float = 0.0
    body_drag_area_m2: float = 0.0
    battery_resistance_ohm: float = 0.0
    servo_time_constant_s: float = 0.02
    servo_rate_per_s: float = 10.0
    aero: Aero | None = None
    gravity_m_s2: float = GRAVITY
    induced_drag_s_per_m: float = 0.0
    ground_effect_n: tuple[float, float, float, float, float] | None = None
    propeller_coefficient_floor: float = 0.0

    # -- construction ---------------------------------------------------------------------------
    # (Files are read by flightmix.formats._flightmix_file.load_airframe: the model reads no files.)
    def to_dict(self) -> dict[str, Any]:
        """The airframe as plain JSON-able data, with the keys of the airframe file format
        (``docs/airframe-format.md``; lengths in m, ``kv_v_s_per_rad``, no defaults left
        out except a rotor's absent ``propeller``, ``motor`` and ``name``).

        ``Airframe.from_dict(a.to_dict(), source=a.source) == a`` for every airframe ``a``.
        Not included: :attr:`source`, :attr:`warnings`, :attr:`lines` (where it was read
        from, not what it is).

        >>> quad = Airframe.from_lists([[0.2, 0.2, 0], [-0.2, -0.2, 0]], ["CCW", "CW"])
        >>> d = quad.to_dict()
        >>> d["rotors"][1]["position_m"], d["rotors"][1]["spin"], sorted(d["motor"])
        ([-0.2, -0.2, 0.0], 'CW', ['kv_v_s_per_rad', 'no_load_current_a', 'resistance_ohm'])
        >>> Airframe.from_dict(d) == quad
        True
        """
        return {"flightmix_airframe": FORMAT_VERSION, **to_plain(self)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, source: str | None = None) -> Airframe:
        """The airframe of :meth:`to_dict`'s data (not yet :meth:`checked`).

        Parameters
        ----------
        data
            A mapping with the keys of :meth:`to_dict` (``flightmix_airframe``, if given, must
            be 1; ``description`` is ignored); absent fields take their defaults.
        source
            Where the data came from, for messages.

        Raises
        ------
        AirframeError
            A field is unknown, a required field is missing, or a part is not a mapping.
        """
        body = dict(data)
        version = body.pop("flightmix_airframe", FORMAT_VERSION)
        if version != FORMAT_VERSION:
            raise AirframeError(
                located(source, None, f"flightmix_airframe: format version {version!r} is not "
                        f"known (this is {FORMAT_VERSION})")
            )  # fmt: skip
        body.pop("description", None)
        result = from_plain(cls, body, "", source)
        return replace(result, source=source)

    @classmethod
    def from_lists(
        cls,
        positions_m: Sequence[Sequence[float]],
        spins: Sequence[str],
        *,
        axes: Sequence[Sequence[float]] | None = None,
        outputs: Sequence[int] | None = None,
        pwm_rate_hz: float = 490.0,
        name: str = "airframe",
        surfaces: Sequence[Surface] = (),
        propeller: Propeller | None = None,
        motor: Motor | None = None,
        battery_max_v: float = 25.0,
        air_density: float = DEFAULT_AIR_DENSITY,
        mass_kg: float = 1.0,
        allow_uncontrolled: Sequence[str] = (),
    ) -> Airframe:
        """An airframe from parallel lists, one entry per rotor.

        Parameters
        ----------
        positions_m
            Rotor positions (n, 3), m from the CG, NED.
        spins
            ``"CCW"`` or ``"CW"`` per rotor, seen from above.
        axes
            Thrust directions (n, 3); default straight up, ``(0, 0, -1)``.
        outputs
            Output channel of each rotor; default ``0..n-1``.
        pwm_rate_hz, name, surfaces, propeller, motor, battery_max_v, air_density, mass_kg,
        allow_uncontrolled
            As in :class:`Airframe` (``pwm_rate_hz`` for every rotor).

        Raises
        ------
        AirframeError
            The lists do not have one entry per rotor.
        """
        n = len(positions_m)
        for label, values in (("spins", spins), ("axes", axes), ("outputs", outputs)):
            if values is not None and len(values) != n:
                raise AirframeError(
                    f"{label}: {len(values)} entries but positions_m has {n} (one per rotor)"
                )
        rotors = tuple(
            Rotor(
                _vector3(positions_m[i], f"positions_m[{i}]"),
                (0.0, 0.0, -1.0) if axes is None else _vector3(axes[i], f"axes[{i}]"),
                spins[i],  # type: ignore[arg-type]  # checked by Airframe.checked
                i if outputs is None else outputs[i],
                pwm_rate_hz,
            )
            for i in range(n)
        )
        return cls(
            name,
            rotors,
            tuple(surfaces),
            propeller or Propeller.firmware_default(),
            motor or Motor.firmware_default(),
            battery_max_v,
            air_density,
            mass_kg,
            allow_uncontrolled=tuple(allow_uncontrolled),
        )

    # -- queries --------------------------------------------------------------------------------
    @property
    def n_actuators(self) -> int:
        """Rotors plus surfaces."""
        return len(self.rotors) + len(self.surfaces)

    def outputs(self) -> list[int]:
        """Output channel of each actuator: rotors first, then surfaces."""
        return [r.output for r in self.rotors] + [s.output for s in self.surfaces]

    def rotor_propeller(self, i: int) -> Propeller:
        """The propeller of rotor ``i``."""
        return self.rotors[i].propeller or self.propeller

    def rotor_motor(self, i: int) -> Motor:
        """The motor of rotor ``i``."""
        return self.rotors[i].motor or self.motor

    def actuator_labels(self) -> list[str]:
        """A short label per actuator (rotors first): the rotor's name or ``rotor0``, ...;
        the surface's name."""
        rotors = [r.name or f"rotor{i}" for i, r in enumerate(self.rotors)]
        return rotors + [s.name for s in self.surfaces]

    def where(self, path: str) -> str:
        """``file:line: field`` (as much as is known) for a message about field ``path``,
        the field named as the file names it (:attr:`names`)."""
        prefix = located(self.source, field_line(self.lines, path), "")
        return f"{prefix}{field_name(self.names, path)}" if path else prefix.rstrip(": ")

    def error(self, path: str, message: str) -> AirframeError:
        """An :class:`AirframeError` about field ``path``, located in the file."""
        where = self.where(path)
        return AirframeError(f"{where}: {message}" if where else message)

    # -- validation (flightmix.model._airframe_checks) ------------------------------------------
    def checked(self) -> Airframe:
        """This airframe validated, with thrust axes normalised and spins in upper case.

        Each field is checked as :meth:`fields_checked` does; then the airframe as a whole: at
        most 10 outputs, each 0..9 and used once, sizes a small aircraft can have, the battery
        above what the motors need to turn, the uncontrolled axes and the aero controls.
        Remarks (an axis that was not a unit vector, a surface that does nothing, ...) are
        added to :attr:`warnings`. Controllability is checked by the design
        (:func:`flightmix.design.design_mixer`), which needs the whole effectiveness matrix.

        Raises
        ------
        AirframeError
            One line naming the file, line and field: no actuators, more than 10 outputs, an
            output outside 0..9 or used twice, a spin other than CCW/CW, a zero or non-finite
            axis, a non-positive diameter, C_T, K_V, voltage, density or mass, ...
        """
        return checks.checked(self)

    def fields_checked(self) -> Airframe:
        """This airframe with each field validated on its own, thrust axes normalised and
        spins in upper case: what a file reader can say of every field as it reads it
        (:func:`flightmix.formats.load_airframe` returns this). What concerns
        the airframe as a whole (how many outputs, which, the battery against the motors,
        plausible sizes, the aero controls) is left to :meth:`checked`.

        Raises
        ------
        AirframeError
            One line naming the file, line and field: no actuators, an output that is not an
            integer, a spin other than CCW/CW, a zero or non-finite axis, a non-positive
            diameter, C_T, K_V, voltage, density or mass, a simulation field out of range.
        """
        return checks.fields_checked(self)


def _vector3(value: Sequence[float], path: str) -> Vector:
    if len(value) != 3:
        raise AirframeError(f"{path}: expected 3 numbers [x, y, z], got {len(value)}")
    return (float(value[0]), float(value[1]), float(value[2]))


def effectiveness(airframe: Airframe) -> NDArray[np.float64]:
    """The 6 x n effectiveness matrix: wrench [Fx, Fy, Fz, Qx, Qy, Qz] per unit actuator command.

    Rotor columns are per Omega^2 (rad^2/s^2): ``F = kT e``, ``Q = r x F - s kQ e`` with
    ``kT``, ``kQ`` from :meth:`Propeller.thrust_gain` and :meth:`Propeller.torque_gain` and
    ``s`` the spin sign (+1 CCW seen from above). Surface columns are per unit servo command.
    Columns are in the order rotors, then surfaces (see :meth:`Airframe.outputs`).
    """
    rho = airframe.air_density
    out = np.zeros((6, airframe.n_actuators), dtype=np.float64)
    for i, rotor in enumerate(airframe.rotors):
        prop = airframe.rotor_propeller(i)
        ex, ey, ez = (float(c) for c in rotor.axis)
        rx, ry, rz = (float(c) for c in rotor.position_m)
        kt = prop.thrust_gain(rho)
        kq = rotor.spin_sign * prop.torque_gain(rho)
        fx, fy, fz = kt * ex, kt * ey, kt * ez
        # Q = r x F - s kQ e
        out[:, i] = (
            fx,
            fy,
            fz,
            ry * fz - rz * fy - kq * ex,
            rz * fx - rx * fz - kq * ey,
            rx * fy - ry * fx - kq * ez,
        )
    for j, s in enumerate(airframe.surfaces):
        out[:3, len(airframe.rotors) + j] = s.force_per_unit
        out[3:, len(airframe.rotors) + j] = s.torque_per_unit
    return out


def ring_rotors(
    n: int,
    arm_m: float,
    first_angle_deg: float,
    spins: Sequence[Spin],
    *,
    z_m: Sequence[float] | None = None,
    angles_deg: Sequence[float] | None = None,
) -> tuple[Rotor, ...]:
    """Upright rotors on a ring of radius ``arm_m``, output i = rotor i, angles clockwise from
    the nose (top view), starting at ``first_angle_deg`` every ``360 / n`` degrees."""
    rotors = []
    for i in range(n):
        a = math.radians(angles_deg[i] if angles_deg is not None else first_angle_deg + i * 360 / n)
        z = 0.0 if z_m is None else z_m[i]
        pos = (round(arm_m * math.cos(a), 12), round(arm_m * math.sin(a), 12), z)
        rotors.append(Rotor(pos, (0.0, 0.0, -1.0), spins[i], i))
    if len(rotors) > N_MIXER_OUTPUTS:
        raise AirframeError(f"at most {N_MIXER_OUTPUTS} outputs, got {len(rotors)} rotors")
    return tuple(rotors)
