"""PX4 control allocation (``CA_*``) parameters, in the parameter file QGroundControl saves and
loads.

File format (QGroundControl developer guide, "Parameter File Format"): ``#`` comment lines, then
one parameter a line, tab separated: ``Vehicle-Id Component-Id Name Value Type``, the type a
MAVLink ``MAV_PARAM_TYPE`` (6 INT32, 9 REAL32).

Parameters (PX4 ``src/modules/control_allocator/module.yaml``, parameter reference):
``CA_AIRFRAME`` (0 = multirotor), ``CA_ROTOR_COUNT``, per rotor ``CA_ROTORn_PX/PY/PZ`` (m, body
FRD = NED body axes), ``CA_ROTORn_AX/AY/AZ`` (thrust axis, default ``(0, 0, -1)``),
``CA_ROTORn_CT`` (thrust = CT u^2 at normalised command u, N) and ``CA_ROTORn_KM`` (torque =
KM x thrust, positive for CCW, negative for CW). PX4's rotor effectiveness is
``moment = CT (r x axis) - CT KM axis``, so KM = s kQ / kT = s C_Q D / C_T with s = +1 for CCW,
the same sign flightmix uses. Rotor n is "Motor n+1", put on output k by
``PWM_MAIN_FUNCk = 101 + n``.

Control surfaces (``CA_AIRFRAME`` 1 fixed wing, 2 standard VTOL): ``CA_SV_CS_COUNT``, per surface
``CA_SV_CSn_TYPE`` (1 left aileron, 2 right aileron, 3 elevator, 4 rudder, 5/6 left/right elevon,
7/8 left/right V-tail, 12 custom, ...), ``CA_SV_CSn_TRQ_R/P/Y`` (roll, pitch and yaw torque per
unit command, unitless scalings, body FRD) and ``CA_SV_CSn_TRIM``; surface n is "Servo n+1", put
on output k by ``PWM_MAIN_FUNCk = 201 + n``. flightmix writes surfaces as type 12 (custom) with
its torques per unit divided by the largest of them (so the largest is 1, the ratios kept), and
reads the scalings back as N m per unit (the units are lost, the directions and ratios kept).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import replace
from typing import Any

import numpy as np

from flightmix.errors import FormatError, located
from flightmix.formats._base import Read, Written, clean, fmt_float32
from flightmix.formats._px4_rotor_model import (
    INVENTED_BATTERY_V,
    MODEL_KEYS,
    MODEL_TAG,
    full_thrust,
    rotor_model,
)
from flightmix.model import GRAVITY, Airframe, Rotor, RotorModel, Surface

__all__ = ["INVENTED_BATTERY_V", "full_thrust", "read", "write"]

_INT, _REAL = 6, 9
_ROTOR_RE = re.compile(r"CA_ROTOR(\d+)_(PX|PY|PZ|AX|AY|AZ|CT|KM)")
_FUNC_RE = re.compile(r"PWM_MAIN_FUNC(\d+)")
_MOTOR_FUNCTION = 101  # Motor 1
_SERVO_FUNCTION = 201  # Servo 1
_MAX_SURFACES = 8  # Servo 1..8
#: CA_AIRFRAME values flightmix reads: multicopter, fixed wing, standard VTOL.
_AIRFRAMES = {0: "Multi-Rotor", 1: "Fixed Wing", 2: "Standard VTOL"}
#: Names of PX4's surface types (CA_SV_CSn_TYPE), for the surfaces read.
_SURFACE_TYPES = {
    1: "left_aileron", 2: "right_aileron", 3: "elevator", 4: "rudder", 5: "left_elevon",
    6: "right_elevon", 7: "left_vtail", 8: "right_vtail", 9: "left_flap", 10: "right_flap",
    11: "airbrake", 12: "surface", 13: "left_atail", 14: "right_atail", 15: "aileron",
    16: "steering", 17: "left_spoiler", 18: "right_spoiler",
}  # fmt: skip
_CUSTOM_SURFACE = 12


def _lines(text: str, source: str) -> dict[str, tuple[float, int, int]]:
    out: dict[str, tuple[float, int, int]] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        if len(parts) != 5:
            raise FormatError(
                located(
                    source,
                    n,
                    "expected 'Vehicle-Id Component-Id Name Value "
                    f"Type' (5 fields), got {len(parts)}",
                )
            )
        name, value, kind = parts[2], parts[3], parts[4]
        if kind not in ("1", "2", "3", "4", "5", "6", "7", "8", "9"):
            raise FormatError(
                located(
                    source,
                    n,
                    f"{name}: type {kind!r} is not a MAVLink parameter type (6 INT32, 9 REAL32)",
                )
            )
        try:
            x = float(value)
        except ValueError:
            raise FormatError(
                located(source, n, f"{name}: expected a number, got {value!r}")
            ) from None
        if not np.isfinite(x):
            raise FormatError(located(source, n, f"{name}: expected a finite number, got {value}"))
        if name in out:
            raise FormatError(
                located(source, n, f"{name}: given twice (first at line {out[name][1]})")
            )
        out[name] = (x, n, int(kind))
    return out


#: A parsed file: parameter name -> (value, line, MAVLink type).
_Entries = dict[str, tuple[float, int, int]]


def _value_of(p: _Entries, source: str, name: str, default: float | None = None) -> float:
    """The value of parameter ``name``, or ``default``; a missing one without default fails."""
    if name in p:
        return p[name][0]
    if default is None:
        raise FormatError(located(source, None, f"{name}: missing"))
    return default


def read(
    text: str,
    source: str,
    default_name: str,
    *,
    mass_kg: float | None = None,
    battery_v: float | None = None,
) -> Read:
    """Read a PX4 multirotor's rotors from a QGroundControl parameter file.

    Every rotor keeps its thrust at full command (``CA_ROTORn_CT``, N) and torque/thrust
    (``CA_ROTORn_KM``, m): the motor, propeller and battery are flightmix's own (from the comment
    line :func:`write` adds) when they give the file's CT and KM, else invented so that they do
    (firmware-default motor and diameter, C_T and C_Q solved for). Mass and battery, which PX4
    does not hold, are ``mass_kg`` (kg) and ``battery_v`` (V) when given; what was invented is
    listed in :attr:`Read.lost`.

    Raises
    ------
    FormatError
        Malformed lines, CA_AIRFRAME other than 0, a missing rotor position, a rotor with KM = 0
        (its spin cannot be told); one line naming file, line and parameter.
    """
    p = _lines(text, source)
    airframe_type, n = _frame_and_count(p, source)
    outputs = _motor_outputs(p, source, n)
    rotors, cts, kms = _rotors(p, source, outputs)
    lost: list[str] = []
    model = rotor_model(text, cts, kms, battery_v, lost)
    if model.per_rotor:
        rotors = [
            replace(r, propeller=prop, motor=model.motor)
            for r, prop in zip(rotors, model.per_rotor, strict=True)
        ]
    surfaces = (
        _read_surfaces(p, source, set(outputs), lost, model.surface_scale) if airframe_type else ()
    )
    if mass_kg is not None:
        mass = mass_kg
    elif model.mass_kg is not None:
        mass = model.mass_kg
    else:
        lift = sum(ct * max(-r.axis[2], 0.0) for ct, r in zip(cts, rotors, strict=True))
        mass = clean(0.5 * lift / GRAVITY, 4) if lift > 0 else 1.0
        why = " (hover at half the rotors' upward thrust at full command)" if lift > 0 else ""
        lost.append(
            f"mass: PX4 does not hold it; invented {mass:g} kg{why}; give the real one with "
            "--mass-kg"
        )
    af = Airframe(
        name=default_name,
        rotors=tuple(rotors),
        surfaces=surfaces,
        propeller=model.propeller,
        motor=model.motor,
        battery_max_v=model.battery_v,
        air_density=model.air_density,
        mass_kg=mass,
        source=source,
    )
    return Read(af, lost=tuple(lost))


def _frame_and_count(p: _Entries, source: str) -> tuple[float, int]:
    """The file's ``CA_AIRFRAME`` (0 when absent) and ``CA_ROTOR_COUNT``, both checked."""
    if "CA_ROTOR_COUNT" not in p:
        raise FormatError(located(source, None, "CA_ROTOR_COUNT: missing (PX4 control allocation)"))
    airframe_type = _value_of(p, source, "CA_AIRFRAME", 0.0)
    if airframe_type not in _AIRFRAMES:
        raise FormatError(
            located(
                source,
                p["CA_AIRFRAME"][1],
                f"CA_AIRFRAME: {airframe_type:g} is not one flightmix reads (0 multicopter, "
                "1 fixed wing, 2 standard VTOL)",
            )
        )
    count = _value_of(p, source, "CA_ROTOR_COUNT")
    if not count.is_integer() or not 1 <= count <= 10:
        raise FormatError(
            located(
                source,
                p["CA_ROTOR_COUNT"][1],
                f"CA_ROTOR_COUNT: expected 1..10 rotors (ROSflight outputs), got {count:g}",
            )
        )
    return airframe_type, int(count)


def _motor_outputs(p: _Entries, source: str, n: int) -> list[int]:
    """The output (0-based) of each of the ``n`` motors: ``PWM_MAIN_FUNCk``, else its index."""
    outputs = list(range(n))
    mapped: dict[int, int] = {}
    for name, (value, line, _kind) in p.items():
        m = _FUNC_RE.fullmatch(name)
        if m and _MOTOR_FUNCTION <= value < _MOTOR_FUNCTION + n:
            k = int(value) - _MOTOR_FUNCTION
            out = int(m.group(1)) - 1
            if not 0 <= out <= 9:
                raise FormatError(
                    located(
                        source,
                        line,
                        f"{name}: Motor {k + 1} on output {out + 1}; ROSflight has outputs 1..10",
                    )
                )
            if k in mapped:
                raise FormatError(
                    located(
                        source, line, f"{name}: Motor {k + 1} is also on output {mapped[k] + 1}"
                    )
                )
            mapped[k] = out
    for k, out in mapped.items():
        outputs[k] = out
    if len(set(outputs)) != n:
        raise FormatError(
            located(
                source,
                None,
                "PWM_MAIN_FUNCx: two motors on one output (set PWM_MAIN_FUNCx for every motor)",
            )
        )
    return outputs


def _rotors(
    p: _Entries, source: str, outputs: list[int]
) -> tuple[list[Rotor], list[float], list[float]]:
    """The rotors on ``outputs`` (one per ``CA_ROTORn``), their CT (N) and their KM (m)."""
    rotors = []
    kms = []
    cts = []

    def get(name: str, default: float | None = None) -> float:
        return _value_of(p, source, name, default)

    for i in range(len(outputs)):
        pos = (get(f"CA_ROTOR{i}_PX"), get(f"CA_ROTOR{i}_PY"), get(f"CA_ROTOR{i}_PZ", 0.0))
        axis = np.array(
            [get(f"CA_ROTOR{i}_A{c}", d) for c, d in zip("XYZ", (0.0, 0.0, -1.0), strict=True)]
        )
        norm = float(np.linalg.norm(axis))
        if norm == 0.0:
            raise FormatError(
                located(
                    source,
                    p.get(f"CA_ROTOR{i}_AX", (0, None))[1],
                    f"CA_ROTOR{i}_AX/AY/AZ: a zero thrust axis",
                )
            )
        km = get(f"CA_ROTOR{i}_KM", 0.05)
        if km == 0.0:
            raise FormatError(
                located(
                    source,
                    p.get(f"CA_ROTOR{i}_KM", (0, None))[1],
                    f"CA_ROTOR{i}_KM: 0 gives no yaw torque, so the rotor's "
                    "spin (CCW or CW) cannot be told",
                )
            )
        ct = get(f"CA_ROTOR{i}_CT", 6.5)
        if ct <= 0.0:
            raise FormatError(
                located(
                    source,
                    p.get(f"CA_ROTOR{i}_CT", (0, None))[1],
                    f"CA_ROTOR{i}_CT: expected a thrust at full command above 0 N, got {ct:g}",
                )
            )
        kms.append(km)
        cts.append(ct)
        axis = axis / norm
        rotors.append(
            Rotor(
                (pos[0], pos[1], pos[2]),
                (float(axis[0]), float(axis[1]), float(axis[2])),
                "CCW" if km > 0 else "CW",
                outputs[i],
            )
        )
    return rotors, cts, kms


def _read_surfaces(
    p: dict[str, tuple[float, int, int]],
    source: str,
    motor_outputs: set[int],
    lost: list[str],
    scale: float | None = None,
) -> tuple[Surface, ...]:
    """The control surfaces of a fixed wing or standard VTOL (see the module docstring)."""
    count_entry = p.get("CA_SV_CS_COUNT")
    count = 0.0 if count_entry is None else count_entry[0]
    if not count.is_integer() or not 0 <= count <= _MAX_SURFACES:
        raise FormatError(
            located(
                source,
                None if count_entry is None else count_entry[1],
                f"CA_SV_CS_COUNT: expected 0..{_MAX_SURFACES} control surfaces, got {count:g}",
            )
        )
    n = int(count)
    servo_outputs: dict[int, int] = {}
    for name, (value, line, _kind) in p.items():
        m = _FUNC_RE.fullmatch(name)
        if m and _SERVO_FUNCTION <= value < _SERVO_FUNCTION + n:
            k, out = int(value) - _SERVO_FUNCTION, int(m.group(1)) - 1
            if not 0 <= out <= 9 or out in motor_outputs or k in servo_outputs:
                raise FormatError(
                    located(
                        source,
                        line,
                        f"{name}: Servo {k + 1} on output {out + 1}, which is not a free "
                        "ROSflight output 1..10 (or the servo is on two outputs)",
                    )
                )
            servo_outputs[k] = out
    surfaces = []
    seen: dict[str, int] = {}
    trims = []
    for i in range(n):
        if i not in servo_outputs:
            raise FormatError(
                located(
                    source, None, f"PWM_MAIN_FUNCx: Servo {i + 1} (CA_SV_CS{i}) is on no output"
                )
            )
        kind = int(p.get(f"CA_SV_CS{i}_TYPE", (_CUSTOM_SURFACE, 0, 0))[0])
        base = _SURFACE_TYPES.get(kind, "surface")
        seen[base] = seen.get(base, 0) + 1
        name = base if seen[base] == 1 else f"{base}{seen[base]}"
        torque = tuple(p.get(f"CA_SV_CS{i}_TRQ_{c}", (0.0, 0, 0))[0] for c in "RPY")
        if p.get(f"CA_SV_CS{i}_TRIM", (0.0, 0, 0))[0] != 0.0:
            trims.append(f"CA_SV_CS{i}_TRIM")
        unit = 1.0 if scale is None else scale
        surfaces.append(
            Surface(name, servo_outputs[i], (unit * torque[0], unit * torque[1], unit * torque[2]))
        )
    if surfaces and scale is not None:
        lost.append(
            f"control surface torques: PX4's unitless CA_SV_CSn_TRQ_R/P/Y scaled by {scale:.6g} "
            "N m (the largest, from flightmix's comment line)"
        )
    elif surfaces:
        lost.append(
            "control surface torques: PX4's CA_SV_CSn_TRQ_R/P/Y are unitless scalings, read "
            "as N m per unit (directions and ratios kept)"
        )
    if trims:
        lost.append(f"surface trims ({', '.join(trims)}): ROSflight servos have no trim")
    return tuple(surfaces)


def _value(x: float, kind: int) -> str:
    return str(int(x)) if kind == _INT else fmt_float32(x)


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write the airframe's rotors as PX4 control-allocation parameters (QGroundControl file).

    ``CA_ROTORn_CT`` is the rotor's thrust at full command from flightmix's motor model
    (``kT Omega_max^2`` at ``battery_max_v``), ``CA_ROTORn_KM = s C_Q D / C_T``; rotor n is put
    on ``PWM_MAIN_FUNC<output+1>``; control surface n on ``PWM_MAIN_FUNC<output+1> = 201 + n``,
    custom type, with its torque per unit divided by the largest one of any surface. When the
    rotors share one propeller and motor, a ``# flightmix rotor model:`` comment line holds
    them, the battery voltage (V), air density (kg/m^3), mass (kg) and that surface scale (N m),
    which :func:`read` uses again when they give the file's CT and KM.
    """
    if not airframe.rotors:
        raise FormatError(
            f"{airframe.name}: rotors: PX4's CA_ROTOR parameters need rotors, and "
            "the airframe has none"
        )
    rotors = sorted(airframe.rotors, key=lambda r: r.output)
    lost: list[str] = []
    surfaces = sorted(airframe.surfaces, key=lambda s: s.output)
    if len(surfaces) > _MAX_SURFACES:
        raise FormatError(
            f"{airframe.name}: surfaces: PX4 has {_MAX_SURFACES} servo functions, the airframe "
            f"{len(surfaces)} surfaces"
        )
    scale = max((abs(c) for s in surfaces for c in s.torque_per_unit), default=0.0)
    if surfaces:
        lost.append(
            f"surfaces ({', '.join(s.name for s in surfaces)}): torques per unit in N m become "
            f"PX4's unitless scalings (divided by {scale:.6g} N m, the largest); their forces "
            "and names are not kept"
        )
    shared = all(r.propeller is None and r.motor is None for r in rotors)
    lost.append(
        "motor and propeller constants, battery, mass: PX4 keeps thrust (CT) and "
        "torque/thrust (KM) coefficients only"
        + (
            " (flightmix notes its own in a comment line, which QGroundControl does not keep)"
            if shared
            else ""
        )
    )
    lost.append("output PWM rates and rotor names")
    lifts = any(r.axis[2] < -0.7 for r in rotors)
    frame = 0 if not surfaces else (2 if lifts else 1)
    params: list[tuple[str, float, int]] = [
        ("CA_AIRFRAME", frame, _INT),
        ("CA_ROTOR_COUNT", len(rotors), _INT),
    ]
    params += _surface_params(surfaces, scale)
    params += _rotor_params(airframe, rotors)
    params.sort(key=lambda t: t[0])
    lines = _header(airframe, frame, scale if shared else None, bool(surfaces))
    lines += [f"1\t1\t{name}\t{_value(v, kind)}\t{kind}" for name, v, kind in params]
    return Written("\n".join(lines) + "\n", lost=tuple(lost))


def _surface_params(surfaces: list[Surface], scale: float) -> list[tuple[str, float, int]]:
    """The ``CA_SV_CS*`` and servo ``PWM_MAIN_FUNC*`` parameters of ``surfaces`` (in output
    order), their torques divided by ``scale`` (N m)."""
    params: list[tuple[str, float, int]] = []
    if surfaces:
        params.append(("CA_SV_CS_COUNT", len(surfaces), _INT))
    for i, surface in enumerate(surfaces):
        trq = [c / scale if scale > 0 else 0.0 for c in surface.torque_per_unit]
        params += [
            (f"CA_SV_CS{i}_TYPE", _CUSTOM_SURFACE, _INT),
            (f"CA_SV_CS{i}_TRQ_R", trq[0], _REAL),
            (f"CA_SV_CS{i}_TRQ_P", trq[1], _REAL),
            (f"CA_SV_CS{i}_TRQ_Y", trq[2], _REAL),
            (f"PWM_MAIN_FUNC{surface.output + 1}", _SERVO_FUNCTION + i, _INT),
        ]
    return params


def _rotor_params(airframe: Airframe, rotors: list[Rotor]) -> list[tuple[str, float, int]]:
    """The ``CA_ROTOR*`` and motor ``PWM_MAIN_FUNC*`` parameters of ``rotors`` (in output
    order): position, axis, CT (N at full command) and KM (m)."""
    params: list[tuple[str, float, int]] = []
    rho = airframe.air_density
    for i, r in enumerate(rotors):
        k = airframe.rotors.index(r)
        prop = airframe.rotor_propeller(k)
        motor = airframe.rotor_motor(k)
        omega = RotorModel.of(prop, motor, rho).omega(airframe.battery_max_v)
        ct = prop.thrust_gain(rho) * omega * omega
        km = r.spin_sign * prop.cq * prop.diameter_m / prop.ct
        params += [
            (f"CA_ROTOR{i}_PX", r.position_m[0], _REAL),
            (f"CA_ROTOR{i}_PY", r.position_m[1], _REAL),
            (f"CA_ROTOR{i}_PZ", r.position_m[2], _REAL),
            (f"CA_ROTOR{i}_AX", r.axis[0], _REAL),
            (f"CA_ROTOR{i}_AY", r.axis[1], _REAL),
            (f"CA_ROTOR{i}_AZ", r.axis[2], _REAL),
            (f"CA_ROTOR{i}_CT", ct, _REAL),
            (f"CA_ROTOR{i}_KM", km, _REAL),
            (f"PWM_MAIN_FUNC{r.output + 1}", _MOTOR_FUNCTION + i, _INT),
        ]
    return params


def _header(
    airframe: Airframe, frame: int, shared_scale: float | None, has_surfaces: bool
) -> list[str]:
    """The comment lines of the file; with ``shared_scale`` (the surface scale, N m, when the
    rotors share one propeller and motor) also flightmix's rotor-model line."""
    lines = [
        "# Onboard parameters for Vehicle 1",
        "#",
        "# Stack: PX4 Pro",
        f"# Vehicle: {_AIRFRAMES[frame]}",
        f"# Written by flightmix convert ({airframe.name}): control allocation only",
        "#",
        "# Vehicle-Id Component-Id Name Value Type",
    ]
    if shared_scale is not None:
        prop, motor = airframe.propeller, airframe.motor
        figures = (
            prop.diameter_m, prop.ct, prop.cq, motor.resistance_ohm, motor.kv_v_s_per_rad,
            motor.no_load_current_a, airframe.battery_max_v, airframe.air_density,
            airframe.mass_kg, shared_scale,
        )  # fmt: skip
        shown = " ".join(
            f"{key}={x!r}"
            for key, x in zip(MODEL_KEYS, figures, strict=True)
            if key != "surface_torque_scale" or has_surfaces
        )
        lines.insert(-1, f"{MODEL_TAG} {shown}")
        lines.insert(-1, "#")
    return lines
