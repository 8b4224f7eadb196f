"""Writing flightmix airframe files (``docs/airframe-format.md``); reading is
:func:`flightmix.design.loads_airframe`.

:func:`dumps_airframe` writes every field of an :class:`~flightmix.design.Airframe` (positions
as ``position_m``, motor constants in V s/rad, diameters in metres, floats in their shortest
exact form), so that :func:`~flightmix.design.loads_airframe` reads back an equal airframe.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from typing import Any

from flightmix.formats.base import Read, Written, fmt_float
from flightmix.model.airframe import FORMAT_VERSION, Airframe, Motor, Propeller, Rotor, Surface

__all__ = ["dumps_airframe", "read", "write"]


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
        YAML text that :func:`flightmix.design.loads_airframe` reads back as an equal airframe.

    Examples
    --------
    >>> import dataclasses
    >>> from flightmix.design import Airframe, loads_airframe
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
    """Read a flightmix airframe file (or roscopter's frame configuration, which the same reader
    understands)."""
    from flightmix.design import loads_airframe

    af = loads_airframe(text, source, default_name=default_name)
    return Read(af, warnings=af.warnings)


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write ``airframe`` as a flightmix airframe file: nothing is lost."""
    return Written(dumps_airframe(airframe))
