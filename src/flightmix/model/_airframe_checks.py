"""The airframe's validation: each field on its own (:func:`fields_checked`, what a file
reader can say as it reads a field) and the airframe as a whole (:func:`checked`: outputs,
plausible sizes, the battery against the motors, the aero controls). Every error is one line
naming the file, line and field (:meth:`flightmix.model.Airframe.error`); remarks go to the
airframe's ``warnings``. :meth:`Airframe.checked` and :meth:`Airframe.fields_checked` are the
public entry points.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from flightmix.model._airframe_parts import (
    AERO_COEFFICIENTS,
    Aero,
    AeroControl,
    Motor,
    Propeller,
    Rotor,
    Surface,
    Vector,
)
from flightmix.model._constants import INCH_M, MIN_MOTOR_KV, WRENCH_AXES
from flightmix.params import N_MIXER_OUTPUTS

if TYPE_CHECKING:
    from flightmix.model._airframe import Airframe

__all__ = ["UNIT_TOLERANCE", "checked", "fields_checked"]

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


def checked(frame: Airframe) -> Airframe:
    """``frame`` validated field by field and as a whole (:meth:`Airframe.checked`).

    Raises
    ------
    AirframeError
        One line naming the file, line and field.
    """
    n = frame.n_actuators
    if n > N_MIXER_OUTPUTS:
        raise frame.error(
            "rotors" if len(frame.rotors) > N_MIXER_OUTPUTS else "surfaces",
            f"{len(frame.rotors)} rotors and {len(frame.surfaces)} surfaces: the mixer has "
            f"at most {N_MIXER_OUTPUTS} outputs (0..9)",
        )
    af = fields_checked(frame)
    warnings = list(af.warnings)
    _plausible_propeller(frame, af.propeller, "propeller", warnings)
    used: dict[int, str] = {}
    for i, rotor in enumerate(af.rotors):
        _output(frame, rotor.output, f"rotors[{i}].output", f"rotors[{i}]", used)
        _plausible_position(frame, rotor, i, warnings)
        if rotor.propeller is not None:
            _plausible_propeller(frame, rotor.propeller, f"rotors[{i}].propeller", warnings)
    for i, s in enumerate(af.surfaces):
        _output(frame, s.output, f"surfaces[{i}].output", f"surfaces[{i}] ({s.name})", used)
    battery = af.battery_max_v
    for i, r in enumerate(af.rotors):
        m = r.motor or af.motor
        if battery <= m.resistance_ohm * m.no_load_current_a:
            path = f"rotors[{i}].motor" if r.motor else "battery_max_v"
            raise frame.error(
                path,
                f"battery_max_v {battery:g} V is not above R i0 = "
                f"{m.resistance_ohm * m.no_load_current_a:g} V: the motor cannot turn",
            )
    allow = []
    for k, axis in enumerate(frame.allow_uncontrolled):
        if axis not in WRENCH_AXES[3:]:
            raise frame.error(
                f"allow_uncontrolled[{k}]",
                f"expected one of Qx, Qy, Qz, got {axis!r}",
            )
        allow.append(axis)
    aero = None if frame.aero is None else _checked_aero(af, frame.aero)
    return replace(
        af,
        allow_uncontrolled=tuple(allow),
        aero=aero,
        warnings=tuple(dict.fromkeys(warnings)),
    )


def fields_checked(frame: Airframe) -> Airframe:
    """``frame`` with each field validated on its own (:meth:`Airframe.fields_checked`).

    Raises
    ------
    AirframeError
        One line naming the file, line and field.
    """
    warnings = list(frame.warnings)
    if not isinstance(frame.name, str) or not frame.name.strip():
        raise frame.error("name", f"expected a non-empty text, got {frame.name!r}")
    if frame.n_actuators == 0:
        raise frame.error("rotors", "the airframe has no rotors and no surfaces")
    propeller = _checked_propeller(frame, frame.propeller, "propeller")
    motor = _checked_motor(frame, frame.motor, "motor")
    battery = _positive(frame, frame.battery_max_v, "battery_max_v", "V")
    rho = _positive(frame, frame.air_density, "air_density", "kg/m^3")
    mass = _positive(frame, frame.mass_kg, "mass_kg", "kg")
    rotors = tuple(_checked_rotor(frame, r, i, warnings) for i, r in enumerate(frame.rotors))
    surfaces = tuple(_checked_surface(frame, s, i, warnings) for i, s in enumerate(frame.surfaces))
    sim = _checked_sim_fields(frame, warnings)
    return replace(
        frame,
        **sim,
        name=frame.name.strip(),
        rotors=rotors,
        surfaces=surfaces,
        propeller=propeller,
        motor=motor,
        battery_max_v=battery,
        air_density=rho,
        mass_kg=mass,
        warnings=tuple(dict.fromkeys(warnings)),
    )


def _plausible_position(frame: Airframe, rotor: Rotor, i: int, warnings: list[str]) -> None:
    """Refuse a rotor more than :data:`MAX_ROTOR_DISTANCE_M` from the CG, warn above
    :data:`LARGE_ROTOR_DISTANCE_M`; the message names the field the file gives (``arm_m``,
    ``z_m`` or ``position_m``; roscopter's ``motor_positions[i]`` through
    :attr:`Airframe.names`)."""
    x, y, z = rotor.position_m
    distance = math.sqrt(x * x + y * y + z * z)
    if distance <= LARGE_ROTOR_DISTANCE_M:
        return
    path, shown = f"rotors[{i}].position_m", f"[{x:g}, {y:g}, {z:g}] m"
    arm = math.hypot(x, y)
    if f"rotors[{i}].arm_m" in frame.lines and arm > LARGE_ROTOR_DISTANCE_M:
        path, shown = f"rotors[{i}].arm_m", f"{arm:g} m"
    elif f"rotors[{i}].z_m" in frame.lines:
        path, shown = f"rotors[{i}].z_m", f"{z:g} m"
    what = (
        f"{shown} puts {rotor.name or f'rotor{i}'} (out {rotor.output}) {distance:.4g} m "
        "from the centre of gravity"
    )
    hint = _unit_hint(
        distance, {"millimetres": 1e-3, "centimetres": 1e-2}, 0.02, LARGE_ROTOR_DISTANCE_M
    )
    if distance > MAX_ROTOR_DISTANCE_M:
        raise frame.error(
            path,
            f"{what}: no aircraft a ROSflight board flies is that large (at most "
            f"{MAX_ROTOR_DISTANCE_M:g} m): {hint}",
        )
    warnings.append(
        f"{frame.where(path)}: {what}, large for a small aircraft (over "
        f"{LARGE_ROTOR_DISTANCE_M:g} m): {hint}"
    )


def _plausible_propeller(frame: Airframe, prop: Propeller, path: str, warnings: list[str]) -> None:
    """Refuse a propeller larger than :data:`MAX_PROPELLER_DIAMETER_M`, warn above
    :data:`LARGE_PROPELLER_DIAMETER_M`; the message names the field the file gives
    (``diameter_m`` or ``diameter_in``; roscopter's ``prop_diameter`` through
    :attr:`Airframe.names`)."""
    d = prop.diameter_m
    if d <= LARGE_PROPELLER_DIAMETER_M:
        return
    field_path, shown, typed = f"{path}.diameter_m", f"{d:g} m", d
    units = {"millimetres": 1e-3, "centimetres": 1e-2, "inches": INCH_M}
    if f"{path}.diameter_in" in frame.lines:
        typed = d / INCH_M
        field_path, shown = f"{path}.diameter_in", f"{typed:g} in ({d:.3g} m)"
        del units["inches"]
    hint = _unit_hint(typed, units, 0.025, LARGE_PROPELLER_DIAMETER_M)
    what = f"a propeller of {shown}"
    if d > MAX_PROPELLER_DIAMETER_M:
        raise frame.error(
            field_path,
            f"{what}: no aircraft a ROSflight board flies has one that large (at most "
            f"{MAX_PROPELLER_DIAMETER_M:g} m); {hint}",
        )
    warnings.append(
        f"{frame.where(field_path)}: {what}, large for a small aircraft (over "
        f"{LARGE_PROPELLER_DIAMETER_M:g} m): {hint}"
    )


def _checked_sim_fields(frame: Airframe, warnings: list[str]) -> dict[str, Any]:
    """The simulation fields validated (inertia symmetric and positive definite); remarks
    are added to ``warnings``."""
    out: dict[str, Any] = {
        name: _non_negative(frame, getattr(frame, name), name, unit)
        for name, unit in (
            ("motor_time_constant_s", "s"),
            ("body_drag_area_m2", "m^2"),
            ("battery_resistance_ohm", "ohm"),
            ("servo_time_constant_s", "s"),
        )
    }
    out["servo_rate_per_s"] = _positive(frame, frame.servo_rate_per_s, "servo_rate_per_s", "1/s")
    out["gravity_m_s2"] = _positive(frame, frame.gravity_m_s2, "gravity_m_s2", "m/s^2")
    out["induced_drag_s_per_m"] = _non_negative(
        frame, frame.induced_drag_s_per_m, "induced_drag_s_per_m", "s/m"
    )
    out["propeller_coefficient_floor"] = _non_negative(
        frame, frame.propeller_coefficient_floor, "propeller_coefficient_floor", "dimensionless"
    )
    if frame.ground_effect_n is not None:
        ge = _ground_effect(frame, frame.ground_effect_n, "ground_effect_n")
        out["ground_effect_n"] = ge
        far = max((float(np.polyval(ge, h)), h) for h in GROUND_EFFECT_FAR_M)
        if far[0] > 0.0:
            warnings.append(
                f"{frame.where('ground_effect_n')}: the ground effect is {far[0]:.3g} N at "
                f"{far[1]:g} m up (it should vanish away from the ground; the polynomial "
                "acts at every height)"
            )
    if frame.inertia_kg_m2 is not None:
        out["inertia_kg_m2"] = _inertia(frame, frame.inertia_kg_m2, "inertia_kg_m2")
    return out


def _checked_aero(frame: Airframe, aero: object) -> Aero:
    if not isinstance(aero, Aero):
        raise frame.error("aero", f"expected an Aero block, got {aero!r}")
    values: dict[str, Any] = {
        name: _positive(frame, getattr(aero, name), f"aero.{name}", unit)
        for name, unit in (
            ("wing_area_m2", "m^2"),
            ("wing_span_m", "m"),
            ("wing_chord_m", "m"),
            ("oswald_efficiency", "Oswald efficiency"),
        )
    }
    for name in AERO_COEFFICIENTS:
        values[name] = _number(frame, getattr(aero, name), f"aero.{name}")
    names = {s.name.strip() for s in frame.surfaces if isinstance(s.name, str)}
    controls = []
    seen: set[str] = set()
    for k, c in enumerate(aero.controls):
        path = f"aero.controls[{k}]"
        if not isinstance(c, AeroControl):
            raise frame.error(path, f"expected a control (surface, rad_per_unit), got {c!r}")
        name = c.surface.strip() if isinstance(c.surface, str) else c.surface
        if name not in names:
            raise frame.error(
                f"{path}.surface",
                f"no surface named {c.surface!r} (surfaces: {', '.join(sorted(names))})",
            )
        if name in seen:
            raise frame.error(f"{path}.surface", f"surface {name!r} is given twice")
        seen.add(name)
        controls.append(AeroControl(name, _vector(frame, c.rad_per_unit, f"{path}.rad_per_unit")))
    values["controls"] = tuple(controls)
    return Aero(**values)


def _ground_effect(
    frame: Airframe, value: object, path: str
) -> tuple[float, float, float, float, float]:
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        raise frame.error(path, f"expected 5 numbers [g0, g1, g2, g3, g4], got {value!r}")
    g = [_number(frame, v, f"{path}[{k}]") for k, v in enumerate(value)]
    if len(g) != 5:
        raise frame.error(
            path,
            f"expected 5 numbers [g0, g1, g2, g3, g4] (N at altitude h: g0 h^4 + ... + g4), "
            f"got {len(g)}",
        )
    return (g[0], g[1], g[2], g[3], g[4])


def _inertia(frame: Airframe, value: object, path: str) -> tuple[Vector, Vector, Vector]:
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        raise frame.error(path, f"expected 3 numbers or a 3 x 3 tensor, got {value!r}")
    rows = [_vector(frame, r, f"{path}[{i}]") for i, r in enumerate(value)]
    if len(rows) != 3:
        raise frame.error(path, f"expected a 3 x 3 tensor, got {len(rows)} rows")
    j = np.array(rows, dtype=np.float64)
    if not np.allclose(j, j.T, rtol=1e-9, atol=1e-12):
        raise frame.error(path, "the inertia tensor is not symmetric")
    eig = np.linalg.eigvalsh(j)
    if eig[0] <= 0.0:
        raise frame.error(
            path, f"the inertia tensor is not positive definite (eigenvalues {eig.tolist()})"
        )
    ordered = sorted(eig)
    if ordered[2] > ordered[0] + ordered[1] + 1e-9 * ordered[2]:
        raise frame.error(
            path,
            "principal moments violate the triangle inequality (no rigid body has them)",
        )
    return (rows[0], rows[1], rows[2])


def _number(frame: Airframe, value: object, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise frame.error(path, f"expected a number, got {value!r}")
    x = float(value)
    if not math.isfinite(x):
        raise frame.error(path, f"expected a finite number, got {value!r}")
    return x


def _positive(frame: Airframe, value: object, path: str, unit: str) -> float:
    x = _number(frame, value, path)
    if x <= 0.0:
        raise frame.error(path, f"expected a positive number ({unit}), got {x:g}")
    return x


def _non_negative(frame: Airframe, value: object, path: str, unit: str) -> float:
    x = _number(frame, value, path)
    if x < 0.0:
        raise frame.error(path, f"expected a number >= 0 ({unit}), got {x:g}")
    return x


def _vector(frame: Airframe, value: object, path: str) -> Vector:
    if isinstance(value, str) or not isinstance(value, Sequence | np.ndarray):
        raise frame.error(path, f"expected 3 numbers [x, y, z], got {value!r}")
    if len(value) != 3:
        raise frame.error(path, f"expected 3 numbers [x, y, z], got {len(value)}")
    x, y, z = (_number(frame, v, f"{path}[{k}]") for k, v in enumerate(value))
    return (x, y, z)


def _output_type(frame: Airframe, value: object, path: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise frame.error(path, f"expected an output channel 0..9, got {value!r}")
    return int(value)


def _output(frame: Airframe, value: object, path: str, label: str, used: dict[int, str]) -> int:
    out = _output_type(frame, value, path)
    if not 0 <= out < N_MIXER_OUTPUTS:
        raise frame.error(path, f"expected an output channel 0..9, got {out}")
    if out in used:
        raise frame.error(path, f"output {out} is already used by {used[out]}")
    used[out] = label
    return out


def _pwm(frame: Airframe, value: object, path: str) -> float:
    rate = _number(frame, value, path)
    if not (0.0 < rate <= 490.0 or 150_000.0 <= rate <= 1_200_000.0):
        raise frame.error(
            path,
            f"expected a PWM rate 1..490 Hz, or 150000..1200000 for DShot, got {rate:g}",
        )
    return rate


def _checked_propeller(frame: Airframe, prop: object, path: str) -> Propeller:
    if not isinstance(prop, Propeller):
        raise frame.error(path, f"expected a Propeller, got {prop!r}")
    polys = {
        name: None if value is None else _vector(frame, value, f"{path}.{name}")
        for name, value in (("ct_poly", prop.ct_poly), ("cq_poly", prop.cq_poly))
    }
    if polys["cq_poly"] is not None and polys["cq_poly"][0] <= 0.0:
        raise frame.error(
            f"{path}.cq_poly[0]",
            f"expected a positive static torque coefficient, got {polys['cq_poly'][0]:g}",
        )
    return Propeller(
        _positive(frame, prop.diameter_m, f"{path}.diameter_m", "m"),
        _positive(frame, prop.ct, f"{path}.ct", "thrust coefficient"),
        _non_negative(frame, prop.cq, f"{path}.cq", "torque coefficient"),
        **polys,
    )


def _checked_motor(frame: Airframe, motor: object, path: str) -> Motor:
    if not isinstance(motor, Motor):
        raise frame.error(path, f"expected a Motor, got {motor!r}")
    kv = _positive(frame, motor.kv_v_s_per_rad, f"{path}.kv_v_s_per_rad", "V s/rad")
    if kv < MIN_MOTOR_KV:
        raise frame.error(
            f"{path}.kv_v_s_per_rad",
            f"{kv:g} V s/rad is below {MIN_MOTOR_KV:g}: the firmware would output 0 on every motor",
        )
    return Motor(
        _non_negative(frame, motor.resistance_ohm, f"{path}.resistance_ohm", "ohm"),
        kv,
        _non_negative(frame, motor.no_load_current_a, f"{path}.no_load_current_a", "A"),
    )


def _checked_rotor(frame: Airframe, r: Rotor, i: int, warnings: list[str]) -> Rotor:
    path = f"rotors[{i}]"
    if not isinstance(r, Rotor):
        raise frame.error(path, f"expected a Rotor, got {r!r}")
    output = _output_type(frame, r.output, f"{path}.output")
    spin = r.spin.strip().upper() if isinstance(r.spin, str) else None
    if spin not in ("CCW", "CW"):
        raise frame.error(f"{path}.spin", f"expected CCW or CW (seen from above), got {r.spin!r}")
    position = _vector(frame, r.position_m, f"{path}.position_m")
    axis = _vector(frame, r.axis, f"{path}.axis")
    norm = math.sqrt(sum(c * c for c in axis))
    if norm == 0.0:
        raise frame.error(
            f"{path}.axis",
            "is a zero vector; expected the unit direction of the thrust, e.g. [0, 0, -1]",
        )
    unit = (axis[0] / norm, axis[1] / norm, axis[2] / norm)
    if abs(norm - 1.0) > UNIT_TOLERANCE:
        shown = ", ".join(f"{c:.6g}" for c in unit)
        warnings.append(
            f"{frame.where(path + '.axis')}: not a unit vector (norm {norm:.6g}); "
            f"normalised to [{shown}]"
        )
    return Rotor(
        position,
        unit,
        spin,  # type: ignore[arg-type]
        output,
        _pwm(frame, r.pwm_rate_hz, f"{path}.pwm_rate_hz"),
        None
        if r.propeller is None
        else _checked_propeller(frame, r.propeller, path + ".propeller"),
        None if r.motor is None else _checked_motor(frame, r.motor, path + ".motor"),
        r.name,
    )


def _checked_surface(frame: Airframe, s: Surface, i: int, warnings: list[str]) -> Surface:
    path = f"surfaces[{i}]"
    if not isinstance(s, Surface):
        raise frame.error(path, f"expected a Surface, got {s!r}")
    if not isinstance(s.name, str) or not s.name.strip():
        raise frame.error(f"{path}.name", f"expected a non-empty text, got {s.name!r}")
    output = _output_type(frame, s.output, f"{path}.output")
    torque = _vector(frame, s.torque_per_unit, f"{path}.torque_per_unit")
    force = _vector(frame, s.force_per_unit, f"{path}.force_per_unit")
    if not any(torque) and not any(force):
        warnings.append(
            f"{frame.where(path)}: surface {s.name!r} gives no torque and no force: "
            "the mixer will not use it"
        )
    return Surface(
        s.name.strip(), output, torque, force, _pwm(frame, s.pwm_rate_hz, f"{path}.pwm_rate_hz")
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
