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
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import MISSING, Field, dataclass, field, fields, is_dataclass, replace
from typing import Any, Literal, TypeVar, get_args, get_type_hints

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import AirframeError as AirframeError  # re-exported (old import path)
from flightmix.errors import located
from flightmix.model import _motor as rotor_model
from flightmix.model._constants import (
    DEFAULT_AIR_DENSITY,
    GRAVITY,
    INCH_M,
    MIN_MOTOR_KV,
    WRENCH_AXES,
)
from flightmix.params import N_MIXER_OUTPUTS, SCHEMA

Spin = Literal["CCW", "CW"]
Vector = tuple[float, float, float]
_T = TypeVar("_T")

#: An axis whose norm differs from 1 by more than this is normalised with a warning.
UNIT_TOLERANCE = 1e-6
#: A rotor farther than this from the CG (m), or a propeller larger than this (m), is refused:
#: no aircraft a ROSflight board flies is that large, and a length typed in millimetres or
#: centimetres (or a diameter in inches) as metres is (a 225 mm arm given as 225).
MAX_ROTOR_DISTANCE_M = 10.0
MAX_PROPELLER_DIAMETER_M = 3.0
#: Above these (m) a rotor distance or a propeller diameter is unusual for a small aircraft:
#: accepted, with a warning naming the field.
LARGE_ROTOR_DISTANCE_M = 3.0
LARGE_PROPELLER_DIAMETER_M = 1.0
#: Heights (m) where a ground-effect polynomial still pushing gets a warning.
GROUND_EFFECT_FAR_M = (5.0, 20.0, 100.0)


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
class Propeller:
    """A propeller: ``diameter_m`` (m) and the thrust and torque coefficients ``ct``, ``cq``
    (thrust = ct rho D^4 Omega^2 / (4 pi^2), torque = cq rho D^5 Omega^2 / (4 pi^2)).

    ``ct_poly`` and ``cq_poly`` (optional, simulation only): rosflight_sim's advance-ratio
    polynomials ``C_T(J) = ct_poly[0] + ct_poly[1] J + ct_poly[2] J^2`` (and ``C_Q`` alike),
    ``J = 2 pi V / (Omega D)`` with ``V`` the axial inflow speed (m/s). When given, the
    simulator uses them instead of ``ct``/``cq`` (which stay what the firmware's motor model and
    the mixer design use).
    """

    diameter_m: float
    ct: float
    cq: float
    ct_poly: Vector | None = None
    cq_poly: Vector | None = None

    @classmethod
    def firmware_default(cls) -> Propeller:
        """The firmware's default PROP_DIAMETER, PROP_CT, PROP_CQ."""
        return cls(
            float(SCHEMA["PROP_DIAMETER"].default),
            float(SCHEMA["PROP_CT"].default),
            float(SCHEMA["PROP_CQ"].default),
        )

    def thrust_gain(self, rho: float) -> float:
        """Thrust per Omega^2, N s^2/rad^2: ``ct rho D^4 / (4 pi^2)``."""
        return rotor_model.thrust_gain(self.ct, rho, self.diameter_m)

    def torque_gain(self, rho: float) -> float:
        """Drag torque per Omega^2, N m s^2/rad^2: ``cq rho D^5 / (4 pi^2)``."""
        return rotor_model.torque_gain(self.cq, rho, self.diameter_m)


@dataclass(frozen=True)
class Motor:
    """A brushless motor: winding ``resistance_ohm``, back-EMF constant ``kv_v_s_per_rad``
    (V s/rad, *not* rpm/V; rpm/V converts as ``60 / (2 pi kv_rpm_per_v)``), and the no-load
    current ``no_load_current_a`` (A)."""

    resistance_ohm: float
    kv_v_s_per_rad: float
    no_load_current_a: float

    @classmethod
    def firmware_default(cls) -> Motor:
        """The firmware's default MOTOR_RESISTANCE, MOTOR_KV, NO_LOAD_CURRENT."""
        return cls(
            float(SCHEMA["MOTOR_RESISTANCE"].default),
            float(SCHEMA["MOTOR_KV"].default),
            float(SCHEMA["NO_LOAD_CURRENT"].default),
        )

    @classmethod
    def from_rpm_per_volt(
        cls, resistance_ohm: float, kv_rpm_per_v: float, no_load_current_a: float
    ) -> Motor:
        """A motor from its rating as sold (``kv_rpm_per_v`` in rpm/V)."""
        return cls(resistance_ohm, cls.kv_from_rpm_per_volt(kv_rpm_per_v), no_load_current_a)

    @staticmethod
    def kv_from_rpm_per_volt(kv_rpm_per_v: float) -> float:
        """Convert a motor constant in rpm/V (as sold) to the firmware's V s/rad.

        >>> round(Motor.kv_from_rpm_per_volt(560.0), 6)
        0.017052
        """
        return 60.0 / (2.0 * math.pi * kv_rpm_per_v)


@dataclass(frozen=True)
class Rotor:
    """One rotor: position (m, from the CG, NED), unit thrust ``axis``, ``spin`` seen from
    above, the mixer ``output`` channel 0..9 it is wired to, its PWM rate (Hz), and optionally
    its own propeller and motor (else the airframe's) and a ``name`` for reports."""

    position_m: Vector
    axis: Vector
    spin: Spin
    output: int
    pwm_rate_hz: float = 490.0
    propeller: Propeller | None = None
    motor: Motor | None = None
    name: str | None = None

    @property
    def spin_sign(self) -> int:
        """+1 for CCW, -1 for CW (seen from above): the sign of the angular velocity on axis."""
        return 1 if self.spin == "CCW" else -1


@dataclass(frozen=True)
class Surface:
    """A servo-driven control surface (or any servo) on mixer ``output`` 0..9: the torque
    (N m) and force (N) on the vehicle per unit of servo command (+1 = full deflection)."""

    name: str
    output: int
    torque_per_unit: Vector = (0.0, 0.0, 0.0)
    force_per_unit: Vector = (0.0, 0.0, 0.0)
    pwm_rate_hz: float = 50.0


#: The aerodynamic coefficients of :class:`Aero` (dimensionless), rosflight_sim's names in the
#: comments (Beard & McLain chapter 4; rates non-dimensional with ``b/(2 V_a)`` or ``c/(2 V_a)``).
AERO_COEFFICIENTS: tuple[str, ...] = (
    "cl_0",  # C_L_O
    "cl_alpha",  # C_L_alpha
    "cl_q",  # C_L_q
    "cl_delta_e",  # C_L_delta_e
    "cd_p",  # C_D_p (parasitic drag)
    "cd_q",  # C_D_q
    "cd_delta_e",  # C_D_delta_e
    "cy_0",  # C_Y_O
    "cy_beta",  # C_Y_beta
    "cy_p",  # C_Y_p
    "cy_r",  # C_Y_r
    "cy_delta_a",  # C_Y_delta_a
    "cy_delta_r",  # C_Y_delta_r
    "cell_0",  # C_ell_O
    "cell_beta",  # C_ell_beta
    "cell_p",  # C_ell_p
    "cell_r",  # C_ell_r
    "cell_delta_a",  # C_ell_delta_a
    "cell_delta_r",  # C_ell_delta_r
    "cm_0",  # C_m_O
    "cm_alpha",  # C_m_alpha
    "cm_q",  # C_m_q
    "cm_delta_e",  # C_m_delta_e
    "cn_0",  # C_n_O
    "cn_beta",  # C_n_beta
    "cn_p",  # C_n_p
    "cn_r",  # C_n_r
    "cn_delta_a",  # C_n_delta_a
    "cn_delta_r",  # C_n_delta_r
)


@dataclass(frozen=True)
class AeroControl:
    """How one servo surface deflects the aerodynamic controls: ``rad_per_unit`` = the
    aileron, elevator and rudder deflections ``(delta_a, delta_e, delta_r)`` in rad per unit of
    servo command (+1 = full deflection), Beard & McLain signs (+delta_e trailing edge down,
    nose down). A V-tail ruddervator gives both delta_e and delta_r."""

    surface: str
    rad_per_unit: Vector


@dataclass(frozen=True)
class Aero:
    """Fixed-wing aerodynamics, rosflight_sim's coefficient model (Beard & McLain chapter 4):
    wing area ``wing_area_m2`` (S), span ``wing_span_m`` (b), mean chord ``wing_chord_m`` (c),
    Oswald efficiency (rosflight_sim: 0.9), the coefficients of :data:`AERO_COEFFICIENTS`
    (default 0), and the surfaces that are aerodynamic controls (``controls``; those act only
    through the coefficients, not through their ``torque_per_unit``).

    ``C_L = cl_0 + cl_alpha alpha`` (no stall), ``C_D = cd_p + C_L^2 / (pi e AR)``,
    ``AR = b^2 / S``; forces and moments as rosflight_sim section 3.6.
    """

    wing_area_m2: float
    wing_span_m: float
    wing_chord_m: float
    oswald_efficiency: float = 0.9
    cl_0: float = 0.0
    cl_alpha: float = 0.0
    cl_q: float = 0.0
    cl_delta_e: float = 0.0
    cd_p: float = 0.0
    cd_q: float = 0.0
    cd_delta_e: float = 0.0
    cy_0: float = 0.0
    cy_beta: float = 0.0
    cy_p: float = 0.0
    cy_r: float = 0.0
    cy_delta_a: float = 0.0
    cy_delta_r: float = 0.0
    cell_0: float = 0.0
    cell_beta: float = 0.0
    cell_p: float = 0.0
    cell_r: float = 0.0
    cell_delta_a: float = 0.0
    cell_delta_r: float = 0.0
    cm_0: float = 0.0
    cm_alpha: float = 0.0
    cm_q: float = 0.0
    cm_delta_e: float = 0.0
    cn_0: float = 0.0
    cn_beta: float = 0.0
    cn_p: float = 0.0
    cn_r: float = 0.0
    cn_delta_a: float = 0.0
    cn_delta_r: float = 0.0
    controls: tuple[AeroControl, ...] = ()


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
        return {"flightmix_airframe": FORMAT_VERSION, **_to_plain(self)}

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
        result = _from_plain(cls, body, "", source)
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

    # -- validation -----------------------------------------------------------------------------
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
        n = self.n_actuators
        if n > N_MIXER_OUTPUTS:
            raise self.error(
                "rotors" if len(self.rotors) > N_MIXER_OUTPUTS else "surfaces",
                f"{len(self.rotors)} rotors and {len(self.surfaces)} surfaces: the mixer has "
                f"at most {N_MIXER_OUTPUTS} outputs (0..9)",
            )
        af = self.fields_checked()
        warnings = list(af.warnings)
        self._plausible_propeller(af.propeller, "propeller", warnings)
        used: dict[int, str] = {}
        for i, rotor in enumerate(af.rotors):
            self._output(rotor.output, f"rotors[{i}].output", f"rotors[{i}]", used)
            self._plausible_position(rotor, i, warnings)
            if rotor.propeller is not None:
                self._plausible_propeller(rotor.propeller, f"rotors[{i}].propeller", warnings)
        for i, s in enumerate(af.surfaces):
            self._output(s.output, f"surfaces[{i}].output", f"surfaces[{i}] ({s.name})", used)
        battery = af.battery_max_v
        for i, r in enumerate(af.rotors):
            m = r.motor or af.motor
            if battery <= m.resistance_ohm * m.no_load_current_a:
                path = f"rotors[{i}].motor" if r.motor else "battery_max_v"
                raise self.error(
                    path,
                    f"battery_max_v {battery:g} V is not above R i0 = "
                    f"{m.resistance_ohm * m.no_load_current_a:g} V: the motor cannot turn",
                )
        allow = []
        for k, axis in enumerate(self.allow_uncontrolled):
            if axis not in WRENCH_AXES[3:]:
                raise self.error(
                    f"allow_uncontrolled[{k}]",
                    f"expected one of Qx, Qy, Qz, got {axis!r}",
                )
            allow.append(axis)
        aero = None if self.aero is None else af._checked_aero(self.aero)
        return replace(
            af,
            allow_uncontrolled=tuple(allow),
            aero=aero,
            warnings=tuple(dict.fromkeys(warnings)),
        )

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
        warnings = list(self.warnings)
        if not isinstance(self.name, str) or not self.name.strip():
            raise self.error("name", f"expected a non-empty text, got {self.name!r}")
        if self.n_actuators == 0:
            raise self.error("rotors", "the airframe has no rotors and no surfaces")
        propeller = self._checked_propeller(self.propeller, "propeller")
        motor = self._checked_motor(self.motor, "motor")
        battery = self._positive(self.battery_max_v, "battery_max_v", "V")
        rho = self._positive(self.air_density, "air_density", "kg/m^3")
        mass = self._positive(self.mass_kg, "mass_kg", "kg")
        rotors = tuple(self._checked_rotor(r, i, warnings) for i, r in enumerate(self.rotors))
        surfaces = tuple(self._checked_surface(s, i, warnings) for i, s in enumerate(self.surfaces))
        sim = self._checked_sim_fields(warnings)
        return replace(
            self,
            **sim,
            name=self.name.strip(),
            rotors=rotors,
            surfaces=surfaces,
            propeller=propeller,
            motor=motor,
            battery_max_v=battery,
            air_density=rho,
            mass_kg=mass,
            warnings=tuple(dict.fromkeys(warnings)),
        )

    def _plausible_position(self, rotor: Rotor, i: int, warnings: list[str]) -> None:
        """Refuse a rotor more than :data:`MAX_ROTOR_DISTANCE_M` from the CG, warn above
        :data:`LARGE_ROTOR_DISTANCE_M`; the message names the field the file gives (``arm_m``,
        ``z_m`` or ``position_m``; roscopter's ``motor_positions[i]`` through :attr:`names`)."""
        x, y, z = rotor.position_m
        distance = math.sqrt(x * x + y * y + z * z)
        if distance <= LARGE_ROTOR_DISTANCE_M:
            return
        path, shown = f"rotors[{i}].position_m", f"[{x:g}, {y:g}, {z:g}] m"
        arm = math.hypot(x, y)
        if f"rotors[{i}].arm_m" in self.lines and arm > LARGE_ROTOR_DISTANCE_M:
            path, shown = f"rotors[{i}].arm_m", f"{arm:g} m"
        elif f"rotors[{i}].z_m" in self.lines:
            path, shown = f"rotors[{i}].z_m", f"{z:g} m"
        what = (
            f"{shown} puts {rotor.name or f'rotor{i}'} (out {rotor.output}) {distance:.4g} m "
            "from the centre of gravity"
        )
        hint = _unit_hint(
            distance, {"millimetres": 1e-3, "centimetres": 1e-2}, 0.02, LARGE_ROTOR_DISTANCE_M
        )
        if distance > MAX_ROTOR_DISTANCE_M:
            raise self.error(
                path,
                f"{what}: no aircraft a ROSflight board flies is that large (at most "
                f"{MAX_ROTOR_DISTANCE_M:g} m): {hint}",
            )
        warnings.append(
            f"{self.where(path)}: {what}, large for a small aircraft (over "
            f"{LARGE_ROTOR_DISTANCE_M:g} m): {hint}"
        )

    def _plausible_propeller(self, prop: Propeller, path: str, warnings: list[str]) -> None:
        """Refuse a propeller larger than :data:`MAX_PROPELLER_DIAMETER_M`, warn above
        :data:`LARGE_PROPELLER_DIAMETER_M`; the message names the field the file gives
        (``diameter_m`` or ``diameter_in``; roscopter's ``prop_diameter`` through
        :attr:`names`)."""
        d = prop.diameter_m
        if d <= LARGE_PROPELLER_DIAMETER_M:
            return
        field_path, shown, typed = f"{path}.diameter_m", f"{d:g} m", d
        units = {"millimetres": 1e-3, "centimetres": 1e-2, "inches": INCH_M}
        if f"{path}.diameter_in" in self.lines:
            typed = d / INCH_M
            field_path, shown = f"{path}.diameter_in", f"{typed:g} in ({d:.3g} m)"
            del units["inches"]
        hint = _unit_hint(typed, units, 0.025, LARGE_PROPELLER_DIAMETER_M)
        what = f"a propeller of {shown}"
        if d > MAX_PROPELLER_DIAMETER_M:
            raise self.error(
                field_path,
                f"{what}: no aircraft a ROSflight board flies has one that large (at most "
                f"{MAX_PROPELLER_DIAMETER_M:g} m); {hint}",
            )
        warnings.append(
            f"{self.where(field_path)}: {what}, large for a small aircraft (over "
            f"{LARGE_PROPELLER_DIAMETER_M:g} m): {hint}"
        )

    def _checked_sim_fields(self, warnings: list[str]) -> dict[str, Any]:
        """The simulation fields validated (inertia symmetric and positive definite); remarks
        are added to ``warnings``."""
        out: dict[str, Any] = {
            name: self._non_negative(getattr(self, name), name, unit)
            for name, unit in (
                ("motor_time_constant_s", "s"),
                ("body_drag_area_m2", "m^2"),
                ("battery_resistance_ohm", "ohm"),
                ("servo_time_constant_s", "s"),
            )
        }
        out["servo_rate_per_s"] = self._positive(self.servo_rate_per_s, "servo_rate_per_s", "1/s")
        out["gravity_m_s2"] = self._positive(self.gravity_m_s2, "gravity_m_s2", "m/s^2")
        out["induced_drag_s_per_m"] = self._non_negative(
            self.induced_drag_s_per_m, "induced_drag_s_per_m", "s/m"
        )
        out["propeller_coefficient_floor"] = self._non_negative(
            self.propeller_coefficient_floor, "propeller_coefficient_floor", "dimensionless"
        )
        if self.ground_effect_n is not None:
            ge = self._ground_effect(self.ground_effect_n, "ground_effect_n")
            out["ground_effect_n"] = ge
            far = max((float(np.polyval(ge, h)), h) for h in GROUND_EFFECT_FAR_M)
            if far[0] > 0.0:
                warnings.append(
                    f"{self.where('ground_effect_n')}: the ground effect is {far[0]:.3g} N at "
                    f"{far[1]:g} m up (it should vanish away from the ground; the polynomial "
                    "acts at every height)"
                )
        if self.inertia_kg_m2 is not None:
            out["inertia_kg_m2"] = self._inertia(self.inertia_kg_m2, "inertia_kg_m2")
        return out

    def _checked_aero(self, aero: object) -> Aero:
        if not isinstance(aero, Aero):
            raise self.error("aero", f"expected an Aero block, got {aero!r}")
        values: dict[str, Any] = {
            name: self._positive(getattr(aero, name), f"aero.{name}", unit)
            for name, unit in (
                ("wing_area_m2", "m^2"),
                ("wing_span_m", "m"),
                ("wing_chord_m", "m"),
                ("oswald_efficiency", "Oswald efficiency"),
            )
        }
        for name in AERO_COEFFICIENTS:
            values[name] = self._number(getattr(aero, name), f"aero.{name}")
        names = {s.name.strip() for s in self.surfaces if isinstance(s.name, str)}
        controls = []
        seen: set[str] = set()
        for k, c in enumerate(aero.controls):
            path = f"aero.controls[{k}]"
            if not isinstance(c, AeroControl):
                raise self.error(path, f"expected a control (surface, rad_per_unit), got {c!r}")
            name = c.surface.strip() if isinstance(c.surface, str) else c.surface
            if name not in names:
                raise self.error(
                    f"{path}.surface",
                    f"no surface named {c.surface!r} (surfaces: {', '.join(sorted(names))})",
                )
            if name in seen:
                raise self.error(f"{path}.surface", f"surface {name!r} is given twice")
            seen.add(name)
            controls.append(AeroControl(name, self._vector(c.rad_per_unit, f"{path}.rad_per_unit")))
        values["controls"] = tuple(controls)
        return Aero(**values)

    def _ground_effect(
        self, value: object, path: str
    ) -> tuple[float, float, float, float, float]:
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise self.error(path, f"expected 5 numbers [g0, g1, g2, g3, g4], got {value!r}")
        g = [self._number(v, f"{path}[{k}]") for k, v in enumerate(value)]
        if len(g) != 5:
            raise self.error(
                path,
                f"expected 5 numbers [g0, g1, g2, g3, g4] (N at altitude h: g0 h^4 + ... + g4), "
                f"got {len(g)}",
            )
        return (g[0], g[1], g[2], g[3], g[4])

    def _inertia(self, value: object, path: str) -> tuple[Vector, Vector, Vector]:
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise self.error(path, f"expected 3 numbers or a 3 x 3 tensor, got {value!r}")
        rows = [self._vector(r, f"{path}[{i}]") for i, r in enumerate(value)]
        if len(rows) != 3:
            raise self.error(path, f"expected a 3 x 3 tensor, got {len(rows)} rows")
        j = np.array(rows, dtype=np.float64)
        if not np.allclose(j, j.T, rtol=1e-9, atol=1e-12):
            raise self.error(path, "the inertia tensor is not symmetric")
        eig = np.linalg.eigvalsh(j)
        if eig[0] <= 0.0:
            raise self.error(
                path, f"the inertia tensor is not positive definite (eigenvalues {eig.tolist()})"
            )
        ordered = sorted(eig)
        if ordered[2] > ordered[0] + ordered[1] + 1e-9 * ordered[2]:
            raise self.error(
                path,
                "principal moments violate the triangle inequality (no rigid body has them)",
            )
        return (rows[0], rows[1], rows[2])

    def _number(self, value: object, path: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
            raise self.error(path, f"expected a number, got {value!r}")
        x = float(value)
        if not math.isfinite(x):
            raise self.error(path, f"expected a finite number, got {value!r}")
        return x

    def _positive(self, value: object, path: str, unit: str) -> float:
        x = self._number(value, path)
        if x <= 0.0:
            raise self.error(path, f"expected a positive number ({unit}), got {x:g}")
        return x

    def _non_negative(self, value: object, path: str, unit: str) -> float:
        x = self._number(value, path)
        if x < 0.0:
            raise self.error(path, f"expected a number >= 0 ({unit}), got {x:g}")
        return x

    def _vector(self, value: object, path: str) -> Vector:
        if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
            raise self.error(path, f"expected 3 numbers [x, y, z], got {value!r}")
        if len(value) != 3:
            raise self.error(path, f"expected 3 numbers [x, y, z], got {len(value)}")
        x, y, z = (self._number(v, f"{path}[{k}]") for k, v in enumerate(value))
        return (x, y, z)

    def _output_type(self, value: object, path: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise self.error(path, f"expected an output channel 0..9, got {value!r}")
        return int(value)

    def _output(self, value: object, path: str, label: str, used: dict[int, str]) -> int:
        out = self._output_type(value, path)
        if not 0 <= out < N_MIXER_OUTPUTS:
            raise self.error(path, f"expected an output channel 0..9, got {out}")
        if out in used:
            raise self.error(path, f"output {out} is already used by {used[out]}")
        used[out] = label
        return out

    def _pwm(self, value: object, path: str) -> float:
        rate = self._number(value, path)
        if not (0.0 < rate <= 490.0 or 150_000.0 <= rate <= 1_200_000.0):
            raise self.error(
                path,
                f"expected a PWM rate 1..490 Hz, or 150000..1200000 for DShot, got {rate:g}",
            )
        return rate

    def _checked_propeller(self, prop: object, path: str) -> Propeller:
        if not isinstance(prop, Propeller):
            raise self.error(path, f"expected a Propeller, got {prop!r}")
        polys = {
            name: None if value is None else self._vector(value, f"{path}.{name}")
            for name, value in (("ct_poly", prop.ct_poly), ("cq_poly", prop.cq_poly))
        }
        if polys["cq_poly"] is not None and polys["cq_poly"][0] <= 0.0:
            raise self.error(
                f"{path}.cq_poly[0]",
                f"expected a positive static torque coefficient, got {polys['cq_poly'][0]:g}",
            )
        return Propeller(
            self._positive(prop.diameter_m, f"{path}.diameter_m", "m"),
            self._positive(prop.ct, f"{path}.ct", "thrust coefficient"),
            self._non_negative(prop.cq, f"{path}.cq", "torque coefficient"),
            **polys,
        )

    def _checked_motor(self, motor: object, path: str) -> Motor:
        if not isinstance(motor, Motor):
            raise self.error(path, f"expected a Motor, got {motor!r}")
        kv = self._positive(motor.kv_v_s_per_rad, f"{path}.kv_v_s_per_rad", "V s/rad")
        if kv < MIN_MOTOR_KV:
            raise self.error(
                f"{path}.kv_v_s_per_rad",
                f"{kv:g} V s/rad is below {MIN_MOTOR_KV:g}: the firmware would output 0 on "
                "every motor",
            )
        return Motor(
            self._non_negative(motor.resistance_ohm, f"{path}.resistance_ohm", "ohm"),
            kv,
            self._non_negative(motor.no_load_current_a, f"{path}.no_load_current_a", "A"),
        )

    def _checked_rotor(self, r: Rotor, i: int, warnings: list[str]) -> Rotor:
        path = f"rotors[{i}]"
        if not isinstance(r, Rotor):
            raise self.error(path, f"expected a Rotor, got {r!r}")
        output = self._output_type(r.output, f"{path}.output")
        spin = r.spin.strip().upper() if isinstance(r.spin, str) else None
        if spin not in ("CCW", "CW"):
            raise self.error(
                f"{path}.spin", f"expected CCW or CW (seen from above), got {r.spin!r}"
            )
        position = self._vector(r.position_m, f"{path}.position_m")
        axis = self._vector(r.axis, f"{path}.axis")
        norm = math.sqrt(sum(c * c for c in axis))
        if norm == 0.0:
            raise self.error(
                f"{path}.axis",
                "is a zero vector; expected the unit direction of the thrust, e.g. [0, 0, -1]",
            )
        unit = (axis[0] / norm, axis[1] / norm, axis[2] / norm)
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            shown = ", ".join(f"{c:.6g}" for c in unit)
            warnings.append(
                f"{self.where(path + '.axis')}: not a unit vector (norm {norm:.6g}); "
                f"normalised to [{shown}]"
            )
        return Rotor(
            position,
            unit,
            spin,  # type: ignore[arg-type]
            output,
            self._pwm(r.pwm_rate_hz, f"{path}.pwm_rate_hz"),
            None
            if r.propeller is None
            else self._checked_propeller(r.propeller, path + ".propeller"),
            None if r.motor is None else self._checked_motor(r.motor, path + ".motor"),
            r.name,
        )

    def _checked_surface(self, s: Surface, i: int, warnings: list[str]) -> Surface:
        path = f"surfaces[{i}]"
        if not isinstance(s, Surface):
            raise self.error(path, f"expected a Surface, got {s!r}")
        if not isinstance(s.name, str) or not s.name.strip():
            raise self.error(f"{path}.name", f"expected a non-empty text, got {s.name!r}")
        output = self._output_type(s.output, f"{path}.output")
        torque = self._vector(s.torque_per_unit, f"{path}.torque_per_unit")
        force = self._vector(s.force_per_unit, f"{path}.force_per_unit")
        if not any(torque) and not any(force):
            warnings.append(
                f"{self.where(path)}: surface {s.name!r} gives no torque and no force: "
                "the mixer will not use it"
            )
        return Surface(
            s.name.strip(), output, torque, force, self._pwm(s.pwm_rate_hz, f"{path}.pwm_rate_hz")
        )


def _unit_hint(typed: float, units: Mapping[str, float], low: float, high: float) -> str:
    """``did you give millimetres (0.225 m)?``: the units in which the number as ``typed``
    would be a plausible length (``low``..``high`` metres), or a plain reminder of the unit.

    >>> _unit_hint(225.0, {"millimetres": 1e-3, "centimetres": 1e-2}, 0.02, 3.0)
    'did you give millimetres (0.225 m) or centimetres (2.25 m)?'
    >>> _unit_hint(1.5, {"millimetres": 1e-3}, 0.025, 1.0)
    'check the unit: lengths are in metres'
    """
    fits = [
        f"{unit} ({typed * factor:.3g} m)"
        for unit, factor in units.items()
        if low <= typed * factor <= high
    ]
    if not fits:
        return "check the unit: lengths are in metres"
    return f"did you give {' or '.join(fits)}?"


#: Format version of :meth:`Airframe.to_dict` (``flightmix_airframe: 1`` in a file).
FORMAT_VERSION = 1


def _serialised(f: Field[Any]) -> bool:
    """Whether dataclass field ``f`` is part of the value (not where it was read from)."""
    return f.compare and f.name != "source"


def _to_plain(obj: Any) -> Any:
    """A dataclass value as plain data, driven by its fields: nested dataclasses become dicts,
    tuples lists; a field whose default is ``None`` is left out while it is ``None``."""
    if is_dataclass(obj) and not isinstance(obj, type):
        out: dict[str, Any] = {}
        for f in fields(obj):
            if not _serialised(f):
                continue
            value = getattr(obj, f.name)
            if value is None and f.default is None:
                continue
            out[f.name] = _to_plain(value)
        return out
    if isinstance(obj, tuple | list):
        return [_to_plain(v) for v in obj]
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        return float(obj)
    return obj


def _part_type(hint: Any) -> type | None:
    """The dataclass a field holds (``Propeller | None``, ``tuple[Rotor, ...]``), if any."""
    if isinstance(hint, type) and is_dataclass(hint):
        return hint
    for arg in get_args(hint):
        found = _part_type(arg)
        if found is not None:
            return found
    return None


def _from_plain(cls: type[_T], data: object, path: str, source: str | None) -> _T:
    """A ``cls`` dataclass from :func:`_to_plain` data, driven by its fields."""
    if not isinstance(data, Mapping):
        raise AirframeError(
            located(source, None, f"{path or 'airframe'}: expected a mapping, got {data!r}")
        )
    known = {f.name: f for f in fields(cls) if _serialised(f)}  # type: ignore[arg-type]
    hints = get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        where = f"{path}.{key}" if path else str(key)
        if key not in known:
            raise AirframeError(
                located(source, None, f"{where}: unknown field (fields: {', '.join(known)})")
            )
        part = _part_type(hints[key])
        if isinstance(value, list | tuple):
            if part is not None:
                kwargs[key] = tuple(
                    _from_plain(part, v, f"{where}[{i}]", source) for i, v in enumerate(value)
                )
            else:
                kwargs[key] = _tuples(value)
        elif part is not None and value is not None:
            kwargs[key] = _from_plain(part, value, where, source)
        else:
            kwargs[key] = value
    try:
        return cls(**kwargs)
    except TypeError:
        missing = [
            n for n, f in known.items() if n not in kwargs and f.default is MISSING
            and f.default_factory is MISSING
        ]  # fmt: skip
        raise AirframeError(
            located(source, None, f"{path or 'airframe'}: missing {', '.join(missing)}")
        ) from None


def _tuples(value: Any) -> Any:
    """Lists (nested too) as tuples: the dataclasses hold tuples."""
    if isinstance(value, list | tuple):
        return tuple(_tuples(v) for v in value)
    return value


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
