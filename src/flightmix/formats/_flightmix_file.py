"""flightmix airframe files (``docs/airframe-format.md``), read and written.

The format, in short::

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

:func:`load_airframe` reads a file of this format, or roscopter's frame configuration (a top
level with ``num_motors`` or ``motor_positions``; :mod:`flightmix.formats._roscopter`). The reader
maps the file onto an :class:`~flightmix.model.Airframe` (units, polar positions) with
the line of every field, and leaves the values' validation to the model: each field's as it
reads (:meth:`Airframe.fields_checked`), the whole airframe's to :meth:`Airframe.checked`; both
name file, line and field in one line:
``quad.yaml:14: rotors[2].spin: expected CCW or CW (seen from above), got 'cw?'``.

:func:`dumps_airframe` writes every field of an :class:`~flightmix.model.Airframe`
(positions as ``position_m``, motor constants in V s/rad, diameters in metres, floats in their
shortest exact form), so that :func:`loads_airframe` reads back an equal airframe.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from typing import Any

from flightmix.errors import AirframeError, located
from flightmix.formats._airframe_yaml import (
    FieldMap,
    FieldReader,
    as_map,
    plain,
    read_mapping,
    read_number,
    read_vector,
    show,
)
from flightmix.formats._base import Read, Written, fmt_float
from flightmix.formats._roscopter import frame_config
from flightmix.model import (
    AERO_COEFFICIENTS,
    DEFAULT_AIR_DENSITY,
    FORMAT_VERSION,
    INCH_M,
    Aero,
    AeroControl,
    Airframe,
    Motor,
    Propeller,
    Rotor,
    Surface,
)
from flightmix.params import N_MIXER_OUTPUTS
from flightmix.textio import read_text

__all__ = ["dumps_airframe", "load_airframe", "loads_airframe", "read", "write"]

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
#: The longest name of an airframe, a rotor or a surface: names label reports and pictures.
MAX_NAME_CHARS = 100
#: The most rotors and surfaces a file may list. A mixer drives 10 outputs, and the design says
#: so for 11 to 64; beyond that the file is refused as it is read (a picture of 1,000 rotors
#: took 12 s).
MAX_ACTUATORS = 64


# -- writing ------------------------------------------------------------------------------------
def _vec(v: tuple[float, float, float]) -> str:
    return "[" + ", ".join(fmt_float(c) for c in v) + "]"


def _text(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)  # a JSON string is a YAML double-quoted scalar


def _prop(p: Propeller) -> str:
    polys = "".join(
        f", {name}: {_vec(v)}" for name, v in (("ct_poly", p.ct_poly), ("cq_poly", p.cq_poly))
        if v is not None
    )  # fmt: skip
    return (
        f"{{diameter_m: {fmt_float(p.diameter_m)}, ct: {fmt_float(p.ct)}, cq: {fmt_float(p.cq)}"
        f"{polys}}}"
    )


def _motor(m: Motor) -> str:
    return (
        f"{{resistance_ohm: {fmt_float(m.resistance_ohm)}, "
        f"kv_v_s_per_rad: {fmt_float(m.kv_v_s_per_rad)}, "
        f"no_load_current_a: {fmt_float(m.no_load_current_a)}}}"
    )


def _rotor(r: Rotor) -> str:
    parts = []
    if r.name is not None:
        parts.append(f"name: {_text(r.name)}")
    parts += [
        f"output: {int(r.output)}",
        f"position_m: {_vec(r.position_m)}",
        f"axis: {_vec(r.axis)}",
        f"spin: {r.spin}",
        f"pwm_rate_hz: {fmt_float(r.pwm_rate_hz)}",
    ]
    if r.propeller is not None:
        parts.append(f"propeller: {_prop(r.propeller)}")
    if r.motor is not None:
        parts.append(f"motor: {_motor(r.motor)}")
    return "  - {" + ", ".join(parts) + "}"


def _surface(s: Surface) -> str:
    return (
        f"  - {{name: {_text(s.name)}, output: {int(s.output)}, "
        f"torque_per_unit: {_vec(s.torque_per_unit)}, force_per_unit: {_vec(s.force_per_unit)}, "
        f"pwm_rate_hz: {fmt_float(s.pwm_rate_hz)}}}"
    )


def dumps_airframe(airframe: Airframe, *, comment: str | None = None) -> str:
    """The flightmix airframe file of ``airframe``.

    Parameters
    ----------
    airframe
        Any airframe (checked or not); every field is written.
    comment
        Written as ``#`` lines at the top (e.g. where the airframe came from).

    Returns
    -------
    str
        YAML text that :func:`loads_airframe` reads back as an equal airframe.

    Examples
    --------
    >>> import dataclasses
    >>> from flightmix.model import Airframe
    >>> af = Airframe.from_lists([[0.2, 0.2, 0], [-0.2, -0.2, 0]], ["CCW", "CW"], name="pair")
    >>> back = loads_airframe(dumps_airframe(af), "pair.yaml")
    >>> back == dataclasses.replace(af, source="pair.yaml")
    True
    """
    lines = []
    if comment:
        lines += [f"# {c}".rstrip() for c in comment.splitlines()]
    lines += [
        f"flightmix_airframe: {FORMAT_VERSION}",
        f"name: {_text(airframe.name)}",
        f"mass_kg: {fmt_float(airframe.mass_kg)}",
        f"battery_max_v: {fmt_float(airframe.battery_max_v)}",
        f"air_density: {fmt_float(airframe.air_density)}",
        f"propeller: {_prop(airframe.propeller)}",
        f"motor: {_motor(airframe.motor)}",
    ]
    lines.append("rotors:" + ("" if airframe.rotors else " []"))
    lines += [_rotor(r) for r in airframe.rotors]
    lines.append("surfaces:" + ("" if airframe.surfaces else " []"))
    lines += [_surface(s) for s in airframe.surfaces]
    allow = ", ".join(airframe.allow_uncontrolled)
    lines.append(f"allow_uncontrolled: [{allow}]")
    if airframe.inertia_kg_m2 is not None:
        rows = ", ".join(_vec(r) for r in airframe.inertia_kg_m2)
        lines.append(f"inertia_kg_m2: [{rows}]")
    for name in (
        "motor_time_constant_s",
        "body_drag_area_m2",
        "battery_resistance_ohm",
        "servo_time_constant_s",
        "servo_rate_per_s",
        "gravity_m_s2",
        "induced_drag_s_per_m",
        "propeller_coefficient_floor",
    ):
        lines.append(f"{name}: {fmt_float(getattr(airframe, name))}")
    if airframe.ground_effect_n is not None:
        lines.append(f"ground_effect_n: [{', '.join(map(fmt_float, airframe.ground_effect_n))}]")
    if airframe.aero is not None:
        # JSON is YAML flow style; floats in their shortest exact form
        lines.append(f"aero: {json.dumps(airframe.to_dict()['aero'])}")
    return "\n".join(lines) + "\n"


def read(text: str, source: str, default_name: str) -> Read:
    """Read a flightmix airframe file (or roscopter's frame configuration, which
    :func:`loads_airframe` understands)."""
    af = loads_airframe(text, source, default_name=default_name)
    return Read(af, warnings=af.warnings)


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write ``airframe`` as a flightmix airframe file: nothing is lost."""
    return Written(dumps_airframe(airframe))


def load_airframe(path: str | os.PathLike[str]) -> Airframe:
    """Read the airframe file at ``path`` (flightmix format or roscopter's frame config).

    Parameters
    ----------
    path
        A YAML file. Messages name it as given.

    Returns
    -------
    Airframe
        As written in the file, each field validated (:meth:`~Airframe.fields_checked`; the
        airframe as a whole is :meth:`~Airframe.checked`'s), with ``source`` set to ``path``,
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
    reader, data = read_mapping(text, source)
    if any(k in data.values for k in ("num_motors", "motor_positions")):
        return frame_config(reader, data, default_name).fields_checked()
    return _read_flightmix(reader, data, default_name).fields_checked()


# -- reading ------------------------------------------------------------------------------------
def _read_flightmix(reader: FieldReader, top: FieldMap, default_name: str) -> Airframe:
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
        propeller = _read_propeller(
            top.sub("propeller", "the shared propeller: diameter_m, ct, cq")
        )
    else:
        propeller = Propeller.firmware_default()
    if rotors_raw or top.has("motor"):
        motor = _read_motor(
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
    rotors = tuple(_read_rotor(item, path, reader) for item, path in rotors_raw)
    surfaces = tuple(_read_surface(item, path, reader) for item, path in surfaces_raw)
    allow: list[str] = []
    for item, path in top.items("allow_uncontrolled", "torque axes, e.g. [Qz]"):
        if not isinstance(item, str):
            raise reader.error(path, f"expected Qx, Qy or Qz, got {show(item)}")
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


def _sim_fields(reader: FieldReader, top: FieldMap) -> dict[str, Any]:
    """The optional simulation fields given in the file (range checks: Airframe.checked)."""
    out: dict[str, Any] = {
        key: top.number(key, "simulation field") for key in _SIM_NUMBERS if top.has(key)
    }
    if top.has("ground_effect_n"):
        raw_ge = top.values["ground_effect_n"]
        if isinstance(raw_ge, list):
            out["ground_effect_n"] = tuple(
                read_number(v, f"ground_effect_n[{k}]", reader) for k, v in enumerate(raw_ge)
            )
        elif raw_ge is not None:
            out["ground_effect_n"] = plain(raw_ge)
    if top.has("aero"):
        out["aero"] = _read_aero(top.sub("aero", "fixed-wing aerodynamics"), reader)
    if top.has("inertia_kg_m2"):
        raw = top.values["inertia_kg_m2"]
        path = "inertia_kg_m2"
        if isinstance(raw, list) and len(raw) == 3 and not any(isinstance(r, list) for r in raw):
            jx, jy, jz = read_vector(raw, path, reader)
            out[path] = ((jx, 0.0, 0.0), (0.0, jy, 0.0), (0.0, 0.0, jz))
        elif isinstance(raw, list) and len(raw) == 3:
            out[path] = tuple(read_vector(r, f"{path}[{i}]", reader) for i, r in enumerate(raw))
        else:
            raise reader.error(
                path,
                "expected 3 principal moments [Jxx, Jyy, Jzz] or a 3 x 3 tensor (kg m^2), "
                f"got {show(raw)}",
            )
    return out


def _read_aero(m: FieldMap, reader: FieldReader) -> Aero:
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
        c = as_map(item, path, reader, "a control: surface, rad_per_unit")
        c.check_keys(_CONTROL_KEYS, "a control")
        controls.append(
            AeroControl(
                c.text("surface", "the name of a surface", max_chars=MAX_NAME_CHARS),
                c.vector("rad_per_unit", "[delta_a, delta_e, delta_r] rad per unit command"),
            )
        )
    return Aero(**values, controls=tuple(controls))


def _read_propeller(m: FieldMap) -> Propeller:
    m.check_keys(_PROPELLER_KEYS, "a propeller")
    if m.has("diameter_m") and m.has("diameter_in"):
        raise m.error("diameter_in", "give diameter_m or diameter_in, not both")
    if m.has("diameter_in"):
        diameter = m.positive("diameter_in", "propeller diameter, inches") * INCH_M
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


def _read_motor(m: FieldMap) -> Motor:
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


def _read_rotor(item: object, path: str, reader: FieldReader) -> Rotor:
    m = as_map(item, path, reader, "a rotor: output, spin, position_m")
    m.check_keys(_ROTOR_KEYS, "a rotor")
    output = plain(m.require("output", "output channel 0..9"))
    spin = plain(m.require("spin", "CCW or CW, seen from above"))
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
        propeller=_read_propeller(m.sub("propeller", "diameter_m, ct, cq"))
        if m.has("propeller")
        else None,
        motor=_read_motor(m.sub("motor", "resistance_ohm, kv, no_load_current_a"))
        if m.has("motor")
        else None,
        name=m.text("name", "a label", max_chars=MAX_NAME_CHARS) if m.has("name") else None,
    )


def _read_surface(item: object, path: str, reader: FieldReader) -> Surface:
    m = as_map(item, path, reader, "a surface: name, output, torque_per_unit")
    m.check_keys(_SURFACE_KEYS, "a surface")
    if not m.has("torque_per_unit") and not m.has("force_per_unit"):
        raise reader.error(
            path, "missing field 'torque_per_unit' (N m per unit command; or force_per_unit)"
        )
    return Surface(
        name=m.text("name", "a label, e.g. aileron", max_chars=MAX_NAME_CHARS),
        output=plain(m.require("output", "output channel 0..9")),
        torque_per_unit=m.vector("torque_per_unit", "[Qx, Qy, Qz] N m per unit", (0.0, 0.0, 0.0)),
        force_per_unit=m.vector("force_per_unit", "[Fx, Fy, Fz] N per unit", (0.0, 0.0, 0.0)),
        pwm_rate_hz=m.number("pwm_rate_hz", "Hz", default=50.0),
    )
