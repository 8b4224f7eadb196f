"""Airframe files: flightmix's YAML format, and roscopter's ``multirotor_frame_config.yaml``.

The flightmix format is documented in ``docs/airframe-format.md``; in short::

    name: quad-x-450              # optional, default the file name
    mass_kg: 1.6
    battery_max_v: 16.8           # BATT_VOLT_MAX
    air_density: 1.225            # optional, kg/m^3
    propeller: {diameter_m: 0.254, ct: 0.11, cq: 0.0068}     # or diameter_in
    motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.6}
    rotors:                       # or kv_v_s_per_rad instead of kv_rpm_per_v
      - {output: 0, position_m: [0.16, 0.16, 0], spin: CCW}  # axis default [0, 0, -1]
      - {output: 1, arm_m: 0.226, angle_deg: 135, spin: CW, pwm_rate_hz: 490}
    surfaces:                     # servos: torque (N m) / force (N) per unit command
      - {name: aileron, output: 5, torque_per_unit: [1.8, 0, 0]}
    allow_uncontrolled: []        # torque axes the airframe may leave uncontrolled

A file whose top level has ``num_motors`` or ``motor_positions`` is read as roscopter's frame
configuration (keys ``num_motors``, ``motor_positions``, ``motor_orientations``,
``motor_directions``, ``vehicle_mass``, ``motor_resistance``, ``air_density``, ``motor_kv``
(V s/rad), ``no_load_current``, ``prop_diameter``, ``max_voltage``, ``prop_ct``, ``prop_cq``):
motor ``i`` on output ``i`` at 490 Hz, ``motor_directions`` -1 = CCW seen from above, +1 = CW
(the sign the convenience script's maths gives; its comment names them from below).

The reader maps the file onto an :class:`~flightmix.model.airframe.Airframe` (units, polar
positions, roscopter's keys) with the line of every field and the file's name for it, and leaves
the values' validation to :meth:`Airframe.checked`, which names file, line and field in one line:
``quad.yaml:14: rotors[2].spin: expected CCW or CW (seen from above), got 'cw?'``.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.errors import located
from flightmix.firmware.schema import N_MIXER_OUTPUTS, short
from flightmix.model.airframe import (
    AERO_COEFFICIENTS,
    FORMAT_VERSION,
    Aero,
    AeroControl,
    Airframe,
    AirframeError,
    Motor,
    Propeller,
    Rotor,
    Surface,
    field_line,
)
from flightmix.model.constants import DEFAULT_AIR_DENSITY
from flightmix.textio import close_matches, read_text
from flightmix.yamlnodes import compose, describe, node_line

__all__ = ["ROSCOPTER_KEYS", "load_airframe", "loads_airframe"]

#: The keys of roscopter's ``multirotor_frame_config.yaml``, all required.
ROSCOPTER_KEYS: tuple[str, ...] = (
    "num_motors",
    "motor_positions",
    "motor_orientations",
    "motor_directions",
    "vehicle_mass",
    "motor_resistance",
    "air_density",
    "motor_kv",
    "no_load_current",
    "prop_diameter",
    "max_voltage",
    "prop_ct",
    "prop_cq",
)

#: The numbers of a roscopter frame configuration and their units (for messages; the ranges:
#: Airframe.checked).
_ROSCOPTER_NUMBERS = {
    "vehicle_mass": "kg",
    "air_density": "kg/m^3",
    "motor_kv": "V s/rad",
    "prop_diameter": "m",
    "max_voltage": "V",
    "prop_ct": "thrust coefficient",
    "motor_resistance": "ohm",
    "no_load_current": "A",
    "prop_cq": "torque coefficient",
}
#: Roscopter's key -> the airframe field it gives.
_ROSCOPTER_FIELDS = {
    "vehicle_mass": "mass_kg",
    "air_density": "air_density",
    "motor_kv": "motor.kv_v_s_per_rad",
    "prop_diameter": "propeller.diameter_m",
    "max_voltage": "battery_max_v",
    "prop_ct": "propeller.ct",
    "motor_resistance": "motor.resistance_ohm",
    "no_load_current": "motor.no_load_current_a",
    "prop_cq": "propeller.cq",
}

#: Optional fields used only by the simulator (flightmix.sim).
_SIM_KEYS = (
    "inertia_kg_m2",
    "motor_time_constant_s",
    "body_drag_area_m2",
    "battery_resistance_ohm",
    "servo_time_constant_s",
    "servo_rate_per_s",
    "gravity_m_s2",
    "induced_drag_s_per_m",
    "propeller_coefficient_floor",
    "ground_effect_n",
    "aero",
)
#: The simulation fields that are one number each (the ranges: Airframe.checked).
_SIM_NUMBERS = _SIM_KEYS[1:-2]
_TOP_KEYS = (
    "flightmix_airframe",
    "name",
    "description",
    "mass_kg",
    "battery_max_v",
    "air_density",
    "propeller",
    "motor",
    "rotors",
    "surfaces",
    "allow_uncontrolled",
    *_SIM_KEYS,
)
_ROTOR_KEYS = (
    "name",
    "output",
    "spin",
    "position_m",
    "arm_m",
    "angle_deg",
    "z_m",
    "axis",
    "pwm_rate_hz",
    "propeller",
    "motor",
)
_SURFACE_KEYS = ("name", "output", "torque_per_unit", "force_per_unit", "pwm_rate_hz")
_PROPELLER_KEYS = ("diameter_m", "diameter_in", "ct", "cq", "ct_poly", "cq_poly")
_AERO_GEOMETRY = ("wing_area_m2", "wing_span_m", "wing_chord_m")
_AERO_KEYS = (*_AERO_GEOMETRY, "oswald_efficiency", *AERO_COEFFICIENTS, "controls")
_CONTROL_KEYS = ("surface", "rad_per_unit")
_MOTOR_KEYS = ("resistance_ohm", "kv_v_s_per_rad", "kv_rpm_per_v", "no_load_current_a")
#: The largest and smallest (non-zero) magnitude of any number of an airframe file, in its SI
#: units: a PWM rate of 600 kHz (DShot600) and a C_Q or an inertia of 1e-6 fit with room to
#: spare; 1e300 or 5e-324 would overflow the mixer's float32 or the design's arithmetic.
MAX_MAGNITUDE = 1e7
MIN_MAGNITUDE = 1e-9
#: The longest name of an airframe, a rotor or a surface: names label reports and pictures.
MAX_NAME_CHARS = 100
#: The most rotors and surfaces a file may list. A mixer drives 10 outputs, and the design says
#: so for 11 to 64; beyond that the file is refused as it is read (a picture of 1,000 rotors
#: took 12 s).
MAX_ACTUATORS = 64

_FLOAT_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_INCH = 0.0254


# -- entry points -------------------------------------------------------------------------------
def load_airframe(path: str | os.PathLike[str]) -> Airframe:
    """Read the airframe file at ``path`` (flightmix format or roscopter's frame config).

    Parameters
    ----------
    path
        A YAML file. Messages name it as given.

    Returns
    -------
    Airframe
        As written in the file and :meth:`~Airframe.checked`, with ``source`` set to ``path``,
        ``lines`` to the line of each field, ``names`` to the file's name of each field where
        it differs, and ``warnings`` to any remarks.

    Raises
    ------
    AirframeError
        The file cannot be read or is wrong; one line naming file, line and field.
    """
    source, text = read_text(path, AirframeError)
    name = os.path.splitext(os.path.basename(source))[0]
    return loads_airframe(text, source, default_name=name)


def loads_airframe(
    text: str, source: str = "<string>", *, default_name: str = "airframe"
) -> Airframe:
    """Read an airframe from ``text``; see :func:`load_airframe`. ``default_name`` is the name
    used when the file gives none (roscopter files never do)."""
    reader = _Reader(source)
    root = compose(text, source, AirframeError)
    if not isinstance(root, MappingNode):
        what = "nothing" if root is None else describe(root, empty="quoted", limit=None)
        raise AirframeError(
            located(
                source,
                None if root is None else node_line(root),
                f"expected a mapping of airframe fields, got {what}",
            )
        )
    data = reader.mapping(root, "")
    if any(k in data.values for k in ("num_motors", "motor_positions")):
        return _roscopter(reader, data, default_name).checked()
    return _flightmix(reader, data, default_name).checked()


# -- YAML with line numbers -----------------------------------------------------------------------
class _Reader:
    """Turns a YAML node tree into plain values, recording the line of every field path."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.lines: dict[str, int] = {}
        self.warnings: list[str] = []
        self._constructor = yaml.constructor.SafeConstructor()

    def error(self, path: str, message: str) -> AirframeError:
        line = field_line(self.lines, path)
        return AirframeError(located(self.source, line, f"{path}: {message}" if path else message))

    def value(self, node: Node, path: str) -> Any:
        self.lines.setdefault(path, node_line(node))
        if isinstance(node, MappingNode):
            return self.mapping(node, path)
        if isinstance(node, SequenceNode):
            return _Seq(
                [self.value(item, f"{path}[{i}]") for i, item in enumerate(node.value)], path
            )
        try:
            return self._constructor.construct_object(node, deep=True)
        except yaml.YAMLError:
            return node.value

    def mapping(self, node: MappingNode, path: str) -> _Map:
        if path:
            self.lines.setdefault(path, node_line(node))
        values: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode) or not isinstance(key_node.value, str):
                raise AirframeError(
                    located(
                        self.source,
                        node_line(key_node),
                        f"{path or 'top level'}: keys must be names",
                    )
                )
            key = str(key_node.value)
            child = f"{path}.{key}" if path else key
            if key in values:
                raise AirframeError(
                    located(
                        self.source,
                        node_line(key_node),
                        f"{child}: given twice (first at line {self.lines[child]})",
                    )
                )
            self.lines[child] = node_line(key_node)
            values[key] = self.value(value_node, child)
        return _Map(self, values, path)


class _Seq(list[Any]):
    """A list that remembers its field path."""

    def __init__(self, items: list[Any], path: str) -> None:
        super().__init__(items)
        self.path = path


class _Map:
    """A mapping read from the file, with typed getters that raise located errors."""

    def __init__(self, reader: _Reader, values: dict[str, Any], path: str) -> None:
        self.reader = reader
        self.values = values
        self.path = path

    def child(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> AirframeError:
        return self.reader.error(self.child(key) if key else self.path, message)

    def has(self, key: str) -> bool:
        return key in self.values

    def check_keys(self, allowed: tuple[str, ...], what: str) -> None:
        for key in self.values:
            if key not in allowed:
                close = close_matches(key, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise self.error(
                    key, f"unknown field of {what}{hint} (fields: {', '.join(allowed)})"
                )

    def require(self, key: str, what: str) -> Any:
        if key not in self.values:
            if self.path:
                raise self.reader.error(self.path, f"missing field {key!r} ({what})")
            raise AirframeError(located(self.reader.source, None, f"{key}: missing ({what})"))
        return self.values[key]

    def number(self, key: str, what: str, default: float | None = None) -> float:
        if key not in self.values:
            if default is not None:
                return default
            self.require(key, what)
        return _number(self.values[key], self.child(key), self.reader)

    def positive(self, key: str, what: str, default: float | None = None) -> float:
        x = self.number(key, what, default)
        if x <= 0.0:
            raise self.error(key, f"expected a positive number ({what}), got {x:g}")
        return x

    def integer(self, key: str, what: str) -> int:
        raw = self.require(key, what)
        if isinstance(raw, bool) or not isinstance(raw, int):
            if isinstance(raw, float) and raw.is_integer():
                return int(raw)
            raise self.error(key, f"expected an integer ({what}), got {_show(raw)}")
        return raw

    def text(
        self, key: str, what: str, default: str | None = None, max_chars: int | None = None
    ) -> str:
        if key not in self.values and default is not None:
            return default
        raw = self.require(key, what)
        if not isinstance(raw, str) or not raw.strip():
            raise self.error(key, f"expected a text ({what}), got {_show(raw)}")
        text = raw.strip()
        if max_chars is not None and len(text) > max_chars:
            raise self.error(
                key, f"expected at most {max_chars} characters ({what}), got {len(text)}"
            )
        return text

    def vector(
        self, key: str, what: str, default: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        if key not in self.values and default is not None:
            return default
        return _vector(self.require(key, what), self.child(key), self.reader)

    def sub(self, key: str, what: str) -> _Map:
        raw = self.require(key, what)
        if not isinstance(raw, _Map):
            raise self.error(key, f"expected a mapping ({what}), got {_show(raw)}")
        return raw

    def items(self, key: str, what: str) -> Iterator[tuple[Any, str]]:
        if key not in self.values:
            return iter(())
        raw = self.values[key]
        if raw is None:
            return iter(())
        if not isinstance(raw, _Seq):
            raise self.error(key, f"expected a list ({what}), got {_show(raw)}")
        return ((item, f"{raw.path}[{i}]") for i, item in enumerate(raw))


def _show(value: object) -> str:
    if isinstance(value, _Map):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if value is None:
        return "nothing"
    return short(value)


def _number(raw: object, path: str, reader: _Reader) -> float:
    if isinstance(raw, bool):
        raise reader.error(path, f"expected a number, got {_show(raw)}")
    if isinstance(raw, int | float):
        x = float(raw)
    elif isinstance(raw, str) and _FLOAT_RE.fullmatch(raw.strip()):
        x = float(raw)  # PyYAML reads 1e-3 (no dot) as text
    else:
        raise reader.error(path, f"expected a number, got {_show(raw)}")
    if not math.isfinite(x):
        raise reader.error(path, f"expected a finite number, got {_show(raw)}")
    if abs(x) > MAX_MAGNITUDE or 0.0 < abs(x) < MIN_MAGNITUDE:
        raise reader.error(
            path,
            f"expected a number between {MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g} in size "
            f"(or 0), got {_show(raw)}: no airframe value is that "
            f"{'large' if abs(x) > 1 else 'small'} in SI units",
        )
    return x


def _vector(raw: object, path: str, reader: _Reader) -> tuple[float, float, float]:
    if not isinstance(raw, list):
        raise reader.error(path, f"expected a list of 3 numbers [x, y, z], got {_show(raw)}")
    if len(raw) != 3:
        raise reader.error(path, f"expected 3 numbers [x, y, z], got {len(raw)}")
    x, y, z = (_number(v, f"{path}[{i}]", reader) for i, v in enumerate(raw))
    return (x, y, z)


def _plain(raw: object) -> Any:
    """A value read from the file as plain data (mappings as dicts, lists as lists), for the
    model's validation to quote."""
    if isinstance(raw, _Map):
        return {k: _plain(v) for k, v in raw.values.items()}
    if isinstance(raw, list):
        return [_plain(v) for v in raw]
    return raw


# -- the flightmix format -------------------------------------------------------------------------
def _flightmix(reader: _Reader, top: _Map, default_name: str) -> Airframe:
    top.check_keys(_TOP_KEYS, "an airframe")
    if top.has("flightmix_airframe"):
        version = top.integer("flightmix_airframe", "format version")
        if version != FORMAT_VERSION:
            raise top.error(
                "flightmix_airframe",
                f"format version {version} is not known (this is {FORMAT_VERSION})",
            )
    name = top.text("name", "airframe name", default=default_name, max_chars=MAX_NAME_CHARS)
    if top.has("description"):
        top.text("description", "free text")
    mass = top.number("mass_kg", "vehicle mass, kg")
    battery = top.number("battery_max_v", "full battery voltage, V (BATT_VOLT_MAX)")
    rho = top.number("air_density", "kg/m^3", default=DEFAULT_AIR_DENSITY)
    rotors_raw = list(top.items("rotors", "the rotors"))
    if rotors_raw or top.has("propeller"):
        propeller = _propeller(top.sub("propeller", "the shared propeller: diameter_m, ct, cq"))
    else:
        propeller = Propeller.firmware_default()
    if rotors_raw or top.has("motor"):
        motor = _motor(
            top.sub("motor", "the shared motor: resistance_ohm, kv_rpm_per_v, no_load_current_a")
        )
    else:
        motor = Motor.firmware_default()
    surfaces_raw = list(top.items("surfaces", "the control surfaces"))
    if len(rotors_raw) + len(surfaces_raw) > MAX_ACTUATORS:
        raise AirframeError(
            located(
                reader.source,
                reader.lines.get("rotors" if rotors_raw else "surfaces"),
                f"rotors, surfaces: expected at most {MAX_ACTUATORS} actuators in all (a mixer "
                f"drives {N_MIXER_OUTPUTS}), got {len(rotors_raw)} rotors and "
                f"{len(surfaces_raw)} surfaces",
            )
        )
    rotors = tuple(_rotor(item, path, reader) for item, path in rotors_raw)
    surfaces = tuple(_surface(item, path, reader) for item, path in surfaces_raw)
    allow: list[str] = []
    for item, path in top.items("allow_uncontrolled", "torque axes, e.g. [Qz]"):
        if not isinstance(item, str):
            raise reader.error(path, f"expected Qx, Qy or Qz, got {_show(item)}")
        allow.append(item.strip())
    return Airframe(
        name=name,
        rotors=rotors,
        surfaces=surfaces,
        propeller=propeller,
        motor=motor,
        battery_max_v=battery,
        air_density=rho,
        mass_kg=mass,
        source=reader.source,
        allow_uncontrolled=tuple(allow),
        warnings=tuple(reader.warnings),
        lines=dict(reader.lines),
        **_sim_fields(reader, top),
    )


def _sim_fields(reader: _Reader, top: _Map) -> dict[str, Any]:
    """The optional simulation fields given in the file (range checks: Airframe.checked)."""
    out: dict[str, Any] = {
        key: top.number(key, "simulation field") for key in _SIM_NUMBERS if top.has(key)
    }
    if top.has("ground_effect_n"):
        raw_ge = top.values["ground_effect_n"]
        if isinstance(raw_ge, list):
            out["ground_effect_n"] = tuple(
                _number(v, f"ground_effect_n[{k}]", reader) for k, v in enumerate(raw_ge)
            )
        elif raw_ge is not None:
            out["ground_effect_n"] = _plain(raw_ge)
    if top.has("aero"):
        out["aero"] = _aero(top.sub("aero", "fixed-wing aerodynamics"), reader)
    if top.has("inertia_kg_m2"):
        raw = top.values["inertia_kg_m2"]
        path = "inertia_kg_m2"
        if isinstance(raw, list) and len(raw) == 3 and not any(isinstance(r, list) for r in raw):
            jx, jy, jz = _vector(raw, path, reader)
            out[path] = ((jx, 0.0, 0.0), (0.0, jy, 0.0), (0.0, 0.0, jz))
        elif isinstance(raw, list) and len(raw) == 3:
            out[path] = tuple(_vector(r, f"{path}[{i}]", reader) for i, r in enumerate(raw))
        else:
            raise reader.error(
                path,
                "expected 3 principal moments [Jxx, Jyy, Jzz] or a 3 x 3 tensor (kg m^2), "
                f"got {_show(raw)}",
            )
    return out


def _as_map(item: object, path: str, reader: _Reader, what: str) -> _Map:
    if not isinstance(item, _Map):
        raise reader.error(path, f"expected a mapping ({what}), got {_show(item)}")
    return item


def _aero(m: _Map, reader: _Reader) -> Aero:
    m.check_keys(_AERO_KEYS, "the aero block")
    values: dict[str, Any] = {
        key: m.number(key, "wing geometry: area m^2, span m, mean chord m")
        for key in _AERO_GEOMETRY
    }
    for key in ("oswald_efficiency", *AERO_COEFFICIENTS):
        if m.has(key):
            values[key] = m.number(key, "aerodynamic coefficient")
    controls = []
    for item, path in m.items("controls", "surface, rad_per_unit"):
        c = _as_map(item, path, reader, "a control: surface, rad_per_unit")
        c.check_keys(_CONTROL_KEYS, "a control")
        controls.append(
            AeroControl(
                c.text("surface", "the name of a surface", max_chars=MAX_NAME_CHARS),
                c.vector("rad_per_unit", "[delta_a, delta_e, delta_r] rad per unit command"),
            )
        )
    return Aero(**values, controls=tuple(controls))


def _propeller(m: _Map) -> Propeller:
    m.check_keys(_PROPELLER_KEYS, "a propeller")
    if m.has("diameter_m") and m.has("diameter_in"):
        raise m.error("diameter_in", "give diameter_m or diameter_in, not both")
    if m.has("diameter_in"):
        diameter = m.positive("diameter_in", "propeller diameter, inches") * _INCH
    else:
        diameter = m.number("diameter_m", "propeller diameter, m")
    polys = {
        key: m.vector(key, "[C_0, C_1, C_2]: C(J) = C_0 + C_1 J + C_2 J^2")
        for key in ("ct_poly", "cq_poly")
        if m.has(key)
    }
    ct_default = polys["ct_poly"][0] if "ct_poly" in polys else None
    cq_default = polys["cq_poly"][0] if "cq_poly" in polys else None
    return Propeller(
        diameter,
        m.number("ct", "thrust coefficient C_T", default=ct_default),
        m.number("cq", "torque coefficient C_Q", default=cq_default),
        **polys,
    )


def _motor(m: _Map) -> Motor:
    m.check_keys(_MOTOR_KEYS, "a motor")
    if m.has("kv_v_s_per_rad") and m.has("kv_rpm_per_v"):
        raise m.error("kv_rpm_per_v", "give kv_v_s_per_rad or kv_rpm_per_v, not both")
    if m.has("kv_rpm_per_v"):
        kv = Motor.kv_from_rpm_per_volt(m.positive("kv_rpm_per_v", "motor rating, rpm/V"))
    else:
        kv = m.number("kv_v_s_per_rad", "back-EMF constant, V s/rad (or give kv_rpm_per_v)")
    return Motor(
        m.number("resistance_ohm", "winding resistance, ohm"),
        kv,
        m.number("no_load_current_a", "no-load current, A"),
    )


def _rotor(item: object, path: str, reader: _Reader) -> Rotor:
    m = _as_map(item, path, reader, "a rotor: output, spin, position_m")
    m.check_keys(_ROTOR_KEYS, "a rotor")
    output = _plain(m.require("output", "output channel 0..9"))
    spin = _plain(m.require("spin", "CCW or CW, seen from above"))
    polar = [k for k in ("arm_m", "angle_deg") if m.has(k)]
    if m.has("position_m"):
        if polar or m.has("z_m"):
            raise m.error(
                "position_m", "give position_m, or arm_m and angle_deg (and z_m), not both"
            )
        position = m.vector("position_m", "[x, y, z] from the CG, m")
    elif polar:
        arm = m.number("arm_m", "distance from the CG in the x-y plane, m")
        angle = math.radians(m.number("angle_deg", "from the nose, clockwise seen from above"))
        z = m.number("z_m", "height, m, NED (negative is up)", default=0.0)
        position = (round(arm * math.cos(angle), 12), round(arm * math.sin(angle), 12), z)
    else:
        m.require("position_m", "[x, y, z] from the CG, m; or arm_m and angle_deg")
        raise AssertionError("unreachable")  # pragma: no cover
    return Rotor(
        position_m=position,
        axis=m.vector("axis", "unit thrust direction", default=(0.0, 0.0, -1.0)),
        spin=spin,
        output=output,
        pwm_rate_hz=m.number("pwm_rate_hz", "Hz", default=490.0),
        propeller=_propeller(m.sub("propeller", "diameter_m, ct, cq"))
        if m.has("propeller")
        else None,
        motor=_motor(m.sub("motor", "resistance_ohm, kv, no_load_current_a"))
        if m.has("motor")
        else None,
        name=m.text("name", "a label", max_chars=MAX_NAME_CHARS) if m.has("name") else None,
    )


def _surface(item: object, path: str, reader: _Reader) -> Surface:
    m = _as_map(item, path, reader, "a surface: name, output, torque_per_unit")
    m.check_keys(_SURFACE_KEYS, "a surface")
    if not m.has("torque_per_unit") and not m.has("force_per_unit"):
        raise reader.error(
            path, "missing field 'torque_per_unit' (N m per unit command; or force_per_unit)"
        )
    return Surface(
        name=m.text("name", "a label, e.g. aileron", max_chars=MAX_NAME_CHARS),
        output=_plain(m.require("output", "output channel 0..9")),
        torque_per_unit=m.vector("torque_per_unit", "[Qx, Qy, Qz] N m per unit", (0.0, 0.0, 0.0)),
        force_per_unit=m.vector("force_per_unit", "[Fx, Fy, Fz] N per unit", (0.0, 0.0, 0.0)),
        pwm_rate_hz=m.number("pwm_rate_hz", "Hz", default=50.0),
    )


# -- roscopter's multirotor_frame_config.yaml -----------------------------------------------------
def _roscopter(reader: _Reader, top: _Map, default_name: str) -> Airframe:
    for key in ROSCOPTER_KEYS:
        if not top.has(key):
            raise AirframeError(
                located(reader.source, None, f"{key}: missing (roscopter frame configuration)")
            )
    for key in top.values:
        if key not in ROSCOPTER_KEYS:
            reader.warnings.append(
                f"{located(reader.source, reader.lines.get(key), key)}: not a roscopter frame "
                "key; ignored"
            )
    n = top.integer("num_motors", "number of motors")
    if not 1 <= n <= N_MIXER_OUTPUTS:
        raise top.error(
            "num_motors", f"expected 1..{N_MIXER_OUTPUTS} motors (outputs 0..9), got {n}"
        )
    lists = {}
    for key in ("motor_positions", "motor_orientations", "motor_directions"):
        items = list(top.items(key, "one entry per motor"))
        if len(items) != n:
            raise top.error(key, f"{len(items)} entries but num_motors is {n}")
        lists[key] = items
    values = {key: top.number(key, unit) for key, unit in _ROSCOPTER_NUMBERS.items()}
    rotors = []
    for i in range(n):
        pos = _vector(lists["motor_positions"][i][0], lists["motor_positions"][i][1], reader)
        axis = _vector(lists["motor_orientations"][i][0], lists["motor_orientations"][i][1], reader)
        d_raw, d_path = lists["motor_directions"][i]
        if isinstance(d_raw, bool) or not isinstance(d_raw, int | float) or d_raw not in (-1, 1):
            raise reader.error(
                d_path, f"expected -1 (CCW seen from above) or 1 (CW), got {_show(d_raw)}"
            )
        rotors.append(Rotor(pos, axis, "CCW" if d_raw == -1 else "CW", i, 490.0))
    # Messages about the model's fields name roscopter's keys and point at their lines.
    names = {field: key for key, field in _ROSCOPTER_FIELDS.items()}
    for i in range(n):
        names[f"rotors[{i}].position_m"] = f"motor_positions[{i}]"
        names[f"rotors[{i}].axis"] = f"motor_orientations[{i}]"
        names[f"rotors[{i}].spin"] = f"motor_directions[{i}]"
    lines = dict(reader.lines)
    for field, key in names.items():
        lines[field] = reader.lines[key]
    for i in range(n):
        lines[f"rotors[{i}]"] = reader.lines[f"motor_positions[{i}]"]
    lines["rotors"] = reader.lines["motor_positions"]
    return Airframe(
        name=default_name,
        rotors=tuple(rotors),
        propeller=Propeller(values["prop_diameter"], values["prop_ct"], values["prop_cq"]),
        motor=Motor(values["motor_resistance"], values["motor_kv"], values["no_load_current"]),
        battery_max_v=values["max_voltage"],
        air_density=values["air_density"],
        mass_kg=values["vehicle_mass"],
        source=reader.source,
        warnings=tuple(reader.warnings),
        lines=lines,
        names=names,
    )
