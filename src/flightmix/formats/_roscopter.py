"""roscopter's ``multirotor_frame_config.yaml``, read and written (``docs/airframe-format.md``).

The file lists the motors in output order (motor i drives output i), each with its position
(m, NED body frame), its unit thrust direction and ``motor_directions`` -1 for CCW seen from
above, +1 for CW (the sign roscopter's ``compute_multirotor_mixing_matrix.py`` applies; its
comment names them the other way round), then one shared motor and propeller, the vehicle mass,
air density and battery voltage (keys ``num_motors``, ``motor_positions``,
``motor_orientations``, ``motor_directions``, ``vehicle_mass``, ``motor_resistance``,
``air_density``, ``motor_kv`` (V s/rad), ``no_load_current``, ``prop_diameter``,
``max_voltage``, ``prop_ct``, ``prop_cq``, all required). Motor ``i`` is on output ``i`` at
490 Hz. :func:`flightmix.formats.load_airframe` reads these files too.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from flightmix.errors import AirframeError, FormatError, located
from flightmix.formats._airframe_yaml import FieldMap, FieldReader, read_mapping, read_vector, show
from flightmix.formats._base import Read, Written, fmt_float
from flightmix.model import Airframe, Motor, Propeller, Rotor
from flightmix.params import N_MIXER_OUTPUTS

__all__ = ["ROSCOPTER_KEYS", "frame_config", "read", "write"]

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


def read(text: str, source: str, default_name: str) -> Read:
    """Read roscopter's frame configuration, each field validated
    (:meth:`~Airframe.fields_checked`)."""
    reader, top = read_mapping(text, source)
    af = frame_config(reader, top, default_name).fields_checked()
    lost = (
        "PWM rates: roscopter's frame file has none (490 Hz assumed)",
        f"name: roscopter's frame file has none ({af.name!r} from the file name)",
    )
    return Read(af, lost=lost, warnings=af.warnings)


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write ``airframe`` as roscopter's ``multirotor_frame_config.yaml``.

    Raises
    ------
    FormatError
        The airframe has no rotors, or its rotors are not on outputs 0..n-1 (roscopter drives
        motor i from output i).
    """
    rotors = sorted(airframe.rotors, key=lambda r: r.output)
    if not rotors:
        raise FormatError(
            f"{airframe.name}: rotors: roscopter's frame file holds motors only, and the "
            "airframe has none"
        )
    outputs = [r.output for r in rotors]
    if outputs != list(range(len(rotors))):
        raise FormatError(
            f"{airframe.name}: rotors[*].output: roscopter drives motor i from output i, but the "
            f"rotors are on outputs {outputs}; put them on outputs 0..{len(rotors) - 1}"
        )
    lost = [f"name {airframe.name!r}: roscopter's frame file has no name"]
    if airframe.surfaces:
        names = ", ".join(s.name for s in airframe.surfaces)
        lost.append(f"surfaces ({names}): roscopter's frame file holds motors only")
    if any(r.propeller is not None or r.motor is not None for r in rotors):
        lost.append("per-rotor propellers and motors: roscopter has one shared motor and propeller")
    if any(r.pwm_rate_hz != 490.0 for r in rotors):
        lost.append("PWM rates: roscopter's frame file has none")
    if any(r.name for r in rotors):
        lost.append("rotor names")
    if airframe.allow_uncontrolled:
        lost.append(f"allow_uncontrolled {list(airframe.allow_uncontrolled)}")

    def vec(v: tuple[float, float, float]) -> str:
        return "[" + ", ".join(fmt_float(c) for c in v) + "]"

    p, m = airframe.propeller, airframe.motor
    lines = [
        f"# roscopter multirotor_frame_config.yaml, written by flightmix convert ({airframe.name})",
        "# motor i drives output i; motor_directions: -1 = CCW seen from above, 1 = CW",
        f"num_motors: {len(rotors)}",
        "motor_positions:",
        *[f"  - {vec(r.position_m)}" for r in rotors],
        "motor_orientations:",
        *[f"  - {vec(r.axis)}" for r in rotors],
        "motor_directions:",
        *[f"  - {-1 if r.spin == 'CCW' else 1}" for r in rotors],
        f"vehicle_mass: {fmt_float(airframe.mass_kg)}   # kg",
        f"motor_resistance: {fmt_float(m.resistance_ohm)}   # ohms",
        f"air_density: {fmt_float(airframe.air_density)}   # kg/m3",
        f"motor_kv: {fmt_float(m.kv_v_s_per_rad)}   # V s/rad",
        f"no_load_current: {fmt_float(m.no_load_current_a)}   # amps",
        f"prop_diameter: {fmt_float(p.diameter_m)}   # meters",
        f"max_voltage: {fmt_float(airframe.battery_max_v)}   # volts",
        f"prop_ct: {fmt_float(p.ct)}",
        f"prop_cq: {fmt_float(p.cq)}",
    ]
    return Written("\n".join(lines) + "\n", lost=tuple(lost))


def frame_config(reader: FieldReader, top: FieldMap, default_name: str) -> Airframe:
    """The airframe of a roscopter frame configuration read by :func:`read_mapping`, not yet
    :meth:`~Airframe.checked` (whose messages then name roscopter's keys and lines).

    Raises
    ------
    AirframeError
        A key is missing, ``num_motors`` is not 1..10 or the lists disagree with it, a
        direction is not -1 or 1, or a value is not a number; one line naming file, line, key.
    """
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
        pos = read_vector(lists["motor_positions"][i][0], lists["motor_positions"][i][1], reader)
        axis = read_vector(
            lists["motor_orientations"][i][0], lists["motor_orientations"][i][1], reader
        )
        d_raw, d_path = lists["motor_directions"][i]
        if isinstance(d_raw, bool) or not isinstance(d_raw, int | float) or d_raw not in (-1, 1):
            raise reader.error(
                d_path, f"expected -1 (CCW seen from above) or 1 (CW), got {show(d_raw)}"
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
