"""ArduPilot: a Lua scripting motor matrix (written and read), and the built-in frames named by
``FRAME_CLASS``/``FRAME_TYPE`` in a saved parameter file (read; written beside the Lua as a
``.parm`` when the airframe is one of them, :func:`builtin_frame`).

Facts (``libraries/AP_Motors/AP_MotorsMatrix.cpp`` and ``AP_Motors_Class.h`` of
``ArduPilot/ardupilot``; the scripting examples in ``libraries/AP_Scripting/examples``):

- ``MotorsMatrix:add_motor_raw(motor_num, roll, pitch, yaw, testing_order)``, then
  ``MotorsMatrix:init(n)`` with ``FRAME_CLASS = 15`` (scripting matrix). ``motor_num`` 0.. is
  motor 1.. (``SERVOn_FUNCTION`` 33.. = Motor1..8, 82.. = Motor9..12); by default motor i is on
  output ``SERVO<i+1>``.
- A built-in motor at ``angle`` degrees (clockwise from the nose) gets roll factor
  ``cos(angle + 90)`` and pitch factor ``cos(angle)``, so roll is positive on the left motors
  (+Qx, right side down) and pitch positive on the front motors (+Qy, nose up); yaw factor +1
  for a CCW motor, -1 for CW (``AP_MOTORS_MATRIX_YAW_FACTOR_CCW/CW``), i.e. +Qz.
- At init, ``normalise_rpy_factors`` scales roll, pitch and yaw **each** to a largest magnitude
  of 0.5 (and throttle to 1): the factors are proportions per axis.
- ``testing_order`` is the order of the motor test, clockwise from the front.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightmix.errors import FormatError, located
from flightmix.formats._base import Read, Written, fmt_float, upright
from flightmix.formats._factors import airframe_from_factors, mixer_factors
from flightmix.model import Airframe, Rotor

__all__ = ["FRAMES", "Frame", "builtin_frame", "frame_params", "read_lua", "read_params", "write"]

_CW, _CCW = -1.0, 1.0
# (kind, a, b, yaw, testing order): kind "angle" a = degrees; kind "raw" a = roll, b = pitch.
_Def = tuple[str, float, float, float, int]


def _ang(*motors: tuple[float, float, int]) -> tuple[_Def, ...]:
    return tuple(("angle", a, 0.0, y, o) for a, y, o in motors)


def _raw(*motors: tuple[float, float, float, int]) -> tuple[_Def, ...]:
    return tuple(("raw", r, p, y, o) for r, p, y, o in motors)


#: Built-in frames (``AP_MotorsMatrix.cpp``), by (FRAME_CLASS, FRAME_TYPE); motor i = entry i.
#: Y6 (class 5) uses its default table for any type other than 10 (Y6B) and 11 (Y6F).
FRAMES: Mapping[tuple[int, int], tuple[str, tuple[_Def, ...]]] = {
    (1, 0): ("QUAD/PLUS", _ang((90, _CCW, 2), (-90, _CCW, 4), (0, _CW, 1), (180, _CW, 3))),
    (1, 1): ("QUAD/X", _ang((45, _CCW, 1), (-135, _CCW, 3), (-45, _CW, 4), (135, _CW, 2))),
    (1, 3): ("QUAD/H", _ang((45, _CW, 1), (-135, _CW, 3), (-45, _CCW, 4), (135, _CCW, 2))),
    (1, 6): ("QUAD/PLUSREV", _ang((90, _CW, 2), (-90, _CW, 4), (0, _CCW, 1), (180, _CCW, 3))),
    (1, 12): ("QUAD/BF_X", _ang((135, _CW, 2), (45, _CCW, 1), (-135, _CCW, 3), (-45, _CW, 4))),
    (1, 13): ("QUAD/DJI_X", _ang((45, _CCW, 1), (-45, _CW, 4), (-135, _CCW, 3), (135, _CW, 2))),
    (1, 14): ("QUAD/CW_X", _ang((45, _CCW, 1), (135, _CW, 2), (-135, _CCW, 3), (-45, _CW, 4))),
    (1, 18): ("QUAD/X_REV", _ang((135, _CCW, 2), (45, _CW, 1), (-135, _CW, 3), (-45, _CCW, 4))),
    (2, 0): ("HEXA/PLUS", _ang((0, _CW, 1), (180, _CCW, 4), (-120, _CW, 5), (60, _CCW, 2),
                               (-60, _CCW, 6), (120, _CW, 3))),
    (2, 1): ("HEXA/X", _ang((90, _CW, 2), (-90, _CCW, 5), (-30, _CW, 6), (150, _CCW, 3),
                            (30, _CCW, 1), (-150, _CW, 4))),
    (2, 13): ("HEXA/DJI_X", _ang((30, _CCW, 1), (-30, _CW, 6), (-90, _CCW, 5), (-150, _CW, 4),
                                 (150, _CCW, 3), (90, _CW, 2))),
    (2, 14): ("HEXA/CW_X", _ang((30, _CCW, 1), (90, _CW, 2), (150, _CCW, 3), (-150, _CW, 4),
                                (-90, _CCW, 5), (-30, _CW, 6))),
    (3, 0): ("OCTA/PLUS", _ang((0, _CW, 1), (180, _CW, 5), (45, _CCW, 2), (135, _CCW, 4),
                               (-45, _CCW, 8), (-135, _CCW, 6), (-90, _CW, 7), (90, _CW, 3))),
    (3, 1): ("OCTA/X", _ang((22.5, _CW, 1), (-157.5, _CW, 5), (67.5, _CCW, 2), (157.5, _CCW, 4),
                            (-22.5, _CCW, 8), (-112.5, _CCW, 6), (-67.5, _CW, 7),
                            (112.5, _CW, 3))),
    (3, 13): ("OCTA/DJI_X", _ang((22.5, _CCW, 1), (-22.5, _CW, 8), (-67.5, _CCW, 7),
                                 (-112.5, _CW, 6), (-157.5, _CCW, 5), (157.5, _CW, 4),
                                 (112.5, _CCW, 3), (67.5, _CW, 2))),
    (3, 14): ("OCTA/CW_X", _ang((22.5, _CCW, 1), (67.5, _CW, 2), (112.5, _CCW, 3),
                                (157.5, _CW, 4), (-157.5, _CCW, 5), (-112.5, _CW, 6),
                                (-67.5, _CCW, 7), (-22.5, _CW, 8))),
    (4, 0): ("OCTAQUAD/PLUS", _ang((0, _CCW, 1), (-90, _CW, 7), (180, _CCW, 5), (90, _CW, 3),
                                   (-90, _CCW, 8), (0, _CW, 2), (90, _CCW, 4), (180, _CW, 6))),
    (4, 1): ("OCTAQUAD/X", _ang((45, _CCW, 1), (-45, _CW, 7), (-135, _CCW, 5), (135, _CW, 3),
                                (-45, _CCW, 8), (45, _CW, 2), (135, _CCW, 4), (-135, _CW, 6))),
    (4, 3): ("OCTAQUAD/H", _ang((45, _CW, 1), (-45, _CCW, 7), (-135, _CW, 5), (135, _CCW, 3),
                                (-45, _CW, 8), (45, _CCW, 2), (135, _CW, 4), (-135, _CCW, 6))),
    (4, 12): ("OCTAQUAD/BF_X", _ang((135, _CW, 3), (45, _CCW, 1), (-135, _CCW, 5), (-45, _CW, 7),
                                    (135, _CCW, 4), (45, _CW, 2), (-135, _CW, 6),
                                    (-45, _CCW, 8))),
    (4, 14): ("OCTAQUAD/CW_X", _ang((45, _CCW, 1), (45, _CW, 2), (135, _CW, 3), (135, _CCW, 4),
                                    (-135, _CCW, 5), (-135, _CW, 6), (-45, _CW, 7),
                                    (-45, _CCW, 8))),
    (5, 10): ("Y6/Y6B", _raw((-1.0, 0.5, _CW, 1), (-1.0, 0.5, _CCW, 2), (0.0, -1.0, _CW, 3),
                             (0.0, -1.0, _CCW, 4), (1.0, 0.5, _CW, 5), (1.0, 0.5, _CCW, 6))),
    (5, 11): ("Y6/Y6F", _raw((0.0, -1.0, _CCW, 3), (-1.0, 0.5, _CCW, 1), (1.0, 0.5, _CCW, 5),
                             (0.0, -1.0, _CW, 4), (-1.0, 0.5, _CW, 2), (1.0, 0.5, _CW, 6))),
    (5, -1): ("Y6/default", _raw((-1.0, 0.666, _CCW, 2), (1.0, 0.666, _CW, 5),
                                 (1.0, 0.666, _CCW, 6), (0.0, -1.333, _CW, 4),
                                 (-1.0, 0.666, _CW, 1), (0.0, -1.333, _CCW, 3))),
}  # fmt: skip
_CLASS_NAMES = {1: "QUAD", 2: "HEXA", 3: "OCTA", 4: "OCTAQUAD", 5: "Y6", 15: "SCRIPTING_MATRIX"}
_LUA_RE = re.compile(r"MotorsMatrix\s*:\s*add_motor_raw\s*\(([^)]*)\)")
_FUNCTION_RE = re.compile(r"SERVO(\d+)_FUNCTION")


def _factors(defs: Sequence[_Def]) -> np.ndarray:
    rows = []
    for kind, a, b, yaw, _order in defs:
        if kind == "angle":
            rows.append([1.0, math.cos(math.radians(a + 90.0)), math.cos(math.radians(a)), yaw])
        else:
            rows.append([1.0, a, b, yaw])
    return np.array(rows, dtype=np.float64)


def _param_lines(text: str, source: str) -> dict[str, tuple[float, int]]:
    """Name -> (value, line) of a saved parameter file: Mission Planner ``NAME,VALUE`` or
    QGroundControl ``SYS COMP NAME VALUE TYPE`` (tab or space separated), ``#`` comments."""
    out: dict[str, tuple[float, int]] = {}
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        parts = [p for p in re.split(r"[,\s]+", line) if p]
        if len(parts) == 5 and parts[0].isdigit() and parts[1].isdigit():
            name, value = parts[2], parts[3]
        elif len(parts) == 2:
            name, value = parts
        else:
            raise FormatError(
                located(
                    source,
                    n,
                    f"expected 'NAME,VALUE' or 'SYS COMP NAME VALUE TYPE', got {line[:40]!r}",
                )
            )
        try:
            out[name] = (float(value), n)
        except ValueError:
            raise FormatError(
                located(source, n, f"{name}: expected a number, got {value!r}")
            ) from None
    return out


def _motor_outputs(params: Mapping[str, tuple[float, int]], n: int, source: str) -> list[int]:
    """Output channel (0-based) of motors 1..n from SERVOx_FUNCTION (default motor i on i)."""
    outputs = list(range(n))
    functions: dict[int, int] = {}
    for name, (value, line) in params.items():
        m = _FUNCTION_RE.fullmatch(name)
        if m:
            fn = int(value)
            motor = fn - 33 if 33 <= fn <= 40 else fn - 82 + 8 if 82 <= fn <= 85 else None
            if motor is not None and motor < n:
                if motor in functions:
                    raise FormatError(
                        located(
                            source,
                            line,
                            f"{name}: Motor{motor + 1} is also on SERVO{functions[motor] + 1}",
                        )
                    )
                functions[motor] = int(m.group(1)) - 1
    for motor, output in functions.items():
        if output > 9:
            raise FormatError(
                located(
                    source,
                    params[f"SERVO{output + 1}_FUNCTION"][1],
                    f"SERVO{output + 1}_FUNCTION: Motor{motor + 1} is on output {output + 1}; "
                    "ROSflight has mixer outputs 1..10 only",
                )
            )
        outputs[motor] = output
    if functions and len(set(outputs)) != n:
        raise FormatError(
            located(
                source,
                None,
                "SERVOx_FUNCTION: motors without their own "
                "output (set SERVOx_FUNCTION for every motor)",
            )
        )
    return outputs


def read_params(text: str, source: str, default_name: str) -> Read:
    """Read a built-in ArduPilot frame from ``FRAME_CLASS``/``FRAME_TYPE`` of a saved parameter
    file, motors mapped to outputs by ``SERVOx_FUNCTION`` where the file sets them.

    Raises
    ------
    FormatError
        No FRAME_CLASS, a class or type flightmix does not know, a malformed line.
    """
    params = _param_lines(text, source)
    if "FRAME_CLASS" not in params:
        raise FormatError(located(source, None, "FRAME_CLASS: missing (ArduPilot frame class)"))
    cls_value, cls_line = params["FRAME_CLASS"]
    type_value, type_line = params.get("FRAME_TYPE", (1.0, cls_line))
    cls, typ = int(cls_value), int(type_value)
    key = (cls, typ) if cls != 5 or typ in (10, 11) else (5, -1)
    if cls == 15:
        raise FormatError(
            located(
                source,
                cls_line,
                "FRAME_CLASS: 15 is a scripting matrix: convert the Lua script that defines it",
            )
        )
    if key not in FRAMES:
        known = ", ".join(f"{c}/{t} {n}" for (c, t), (n, _) in FRAMES.items() if t >= 0)
        where = type_line if cls in _CLASS_NAMES else cls_line
        raise FormatError(
            located(
                source,
                where,
                f"FRAME_CLASS/FRAME_TYPE: {cls}/{typ} is not a frame flightmix "
                f"reads (known: {known}, 5/any Y6)",
            )
        )
    label, defs = FRAMES[key]
    outputs = _motor_outputs(params, len(defs), source)
    places = [
        located(source, cls_line, f"FRAME_CLASS {label} motor {i + 1}") for i in range(len(defs))
    ]
    af = airframe_from_factors(default_name, outputs, _factors(defs), places, source=source)
    lost = [
        f"sizes: ArduPilot's built-in frame {label} holds directions only (nominal 0.25 m arms)",
        "motor and propeller constants, battery, mass: not read from the ArduPilot parameters",
        "testing order (clockwise motor test)",
    ]
    return Read(af, lost=tuple(lost))


def read_lua(text: str, source: str, default_name: str) -> Read:
    """Read the ``MotorsMatrix:add_motor_raw`` calls of a Lua scripting motor matrix (numeric
    arguments only). Motor ``motor_num`` is taken as output ``motor_num``."""
    rows = []
    outputs = []
    where = []
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("--", 1)[0]
        m = _LUA_RE.search(line)
        if not m:
            continue
        args = [a.strip() for a in m.group(1).split(",")]
        if len(args) not in (5, 6):
            raise FormatError(
                located(
                    source,
                    n,
                    "add_motor_raw: expected (motor_num, roll, pitch, "
                    f"yaw, testing_order), got {len(args)} arguments",
                )
            )
        try:
            values = [float(a) for a in args]
        except ValueError:
            raise FormatError(
                located(source, n, f"add_motor_raw: arguments must be numbers, got {m.group(1)!r}")
            ) from None
        motor = values[0]
        if not motor.is_integer() or not 0 <= motor <= 9:
            raise FormatError(
                located(
                    source,
                    n,
                    f"add_motor_raw motor_num: expected 0..9 (ROSflight outputs), got {args[0]}",
                )
            )
        if int(motor) in outputs:
            raise FormatError(
                located(source, n, f"add_motor_raw motor_num: {int(motor)} given twice")
            )
        throttle = values[5] if len(values) == 6 else 1.0
        rows.append([throttle, values[1], values[2], values[3]])
        outputs.append(int(motor))
        where.append(located(source, n, f"add_motor_raw motor {int(motor)}"))
    if not rows:
        raise FormatError(
            located(source, None, "add_motor_raw: no MotorsMatrix:add_motor_raw calls found")
        )
    af = airframe_from_factors(default_name, outputs, np.array(rows), where, source=source)
    lost = [
        "sizes, motor and propeller constants, battery, mass: not in a motor matrix "
        "(nominal 0.25 m arms)",
        "testing order",
    ]
    return Read(af, lost=tuple(lost))


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write the airframe's lift rotors as an ArduPilot Lua scripting motor matrix.

    Motor ``motor_num`` is the rotor's ROSflight output (ArduPilot motor ``output + 1``, on
    ``SERVO<output+1>`` by default). Roll and pitch factors share one scale (ArduPilot then
    scales each axis to 0.5 itself).
    """
    lost: list[str] = []
    rotors, factors = mixer_factors(airframe, lost, "ArduPilot's motor matrix")
    if np.any(np.abs(factors[:, 0] - 1.0) > 1e-6):
        lost.append(
            "throttle factors other than 1 (rotors with their own propellers): the Lua "
            "add_motor_raw call takes none"
        )
    angles = [math.degrees(math.atan2(r.position_m[1], r.position_m[0])) % 360.0 for r in rotors]
    order = {
        k: rank + 1
        for rank, k in enumerate(sorted(range(len(rotors)), key=lambda k: (angles[k], k)))
    }
    lines = [
        f"-- ArduPilot scripting motor matrix, written by flightmix convert ({airframe.name}).",
        "-- Set FRAME_CLASS = 15 (Scripting Matrix) and SCR_ENABLE = 1, put this file in",
        "-- APM/scripts. motor_num i is Motor i+1 (SERVO<i+1> by default, the ROSflight output i).",
        "-- add_motor_raw(motor_num, roll, pitch, yaw, testing_order): roll + right side down,",
        "-- pitch + nose up, yaw + on CCW motors (seen from above).",
    ]
    for k, (r, (_thr, roll, pitch, yaw)) in enumerate(zip(rotors, factors, strict=True)):
        args = ", ".join(fmt_float(v, 6) for v in (roll, pitch, yaw))
        lines.append(f"MotorsMatrix:add_motor_raw({r.output}, {args}, {order[k]})")
    lines += [
        f'assert(MotorsMatrix:init({len(rotors)}), "Failed to init MotorsMatrix")',
        'motors:set_frame_string("flightmix ' + _lua_text(airframe.name) + '")',
    ]
    lost.append("output PWM rates")
    frame, why = builtin_frame(airframe, rotors, factors)
    parm, note = frame_params(airframe.name, rotors, frame, why)
    return Written(
        "\n".join(lines) + "\n", lost=tuple(lost), companion=(".parm", parm), notes=(note,)
    )


#: Largest difference of a factor (each of throttle, roll, pitch and yaw scaled to a largest of
#: 1, as ArduPilot's ``normalise_rpy_factors`` scales roll, pitch and yaw each at init) between
#: the airframe's mixer and a built-in frame's for it to be that frame.
FRAME_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Frame:
    """A built-in ArduPilot frame the airframe is: ``FRAME_CLASS``/``FRAME_TYPE``, its label
    (``QUAD/X``), and for ArduPilot's motor i (Motor i+1) the ROSflight output it drives."""

    frame_class: int
    frame_type: int
    label: str
    outputs: tuple[int, ...]


def _scaled(factors: np.ndarray) -> np.ndarray:
    """Factors with each column scaled to a largest magnitude of 1: what ArduPilot flies does
    not depend on those scales (``normalise_rpy_factors``)."""
    f = np.array(factors, dtype=np.float64)
    for k in range(4):
        f[:, k] /= max(float(np.abs(f[:, k]).max()), 1e-300)
    return f


def builtin_frame(
    airframe: Airframe, rotors: Sequence[Rotor], factors: np.ndarray
) -> tuple[Frame | None, str]:
    """The built-in frame (:data:`FRAMES`) whose motors are the airframe's lift ``rotors`` with
    mixing ``factors`` (from :func:`~flightmix.formats._factors.mixer_factors`), each factor
    within :data:`FRAME_TOLERANCE`, and ArduPilot's motor numbering; or ``None`` and why not.
    The first match in :data:`FRAMES` order is taken (``QUAD/X`` before ``QUAD/DJI_X``, ...).
    Only an airframe of upright rotors alone can be one."""
    if airframe.surfaces:
        return None, "it has control surfaces"
    if len(rotors) != len(airframe.rotors) or not all(upright(r.axis) for r in rotors):
        return None, "not every rotor is an upright lift rotor"
    ours = _scaled(factors)
    for (cls, typ), (label, defs) in FRAMES.items():
        if len(defs) != len(rotors):
            continue
        theirs = _scaled(_factors(defs))
        outputs: list[int] = []
        for row in theirs:
            close = [
                j
                for j in range(len(rotors))
                if float(np.abs(ours[j] - row).max()) <= FRAME_TOLERANCE
            ]
            if len(close) != 1 or rotors[close[0]].output in outputs:
                break
            outputs.append(rotors[close[0]].output)
        else:
            return Frame(cls, 0 if typ < 0 else typ, label, tuple(outputs)), ""
    return None, (
        f"its {len(rotors)} rotors' mixing factors are not those of any built-in frame "
        f"(within {FRAME_TOLERANCE:g}: positions, spins)"
    )


def _servo_function(motor: int) -> int:
    """``SERVOn_FUNCTION`` of ArduPilot's motor ``motor`` (0-based): Motor1..8 = 33..40,
    Motor9..12 = 82..85."""
    return 33 + motor if motor < 8 else 82 + motor - 8


def frame_params(
    name: str, rotors: Sequence[Rotor], frame: Frame | None, why: str
) -> tuple[str, str]:
    """The ``.parm`` file (Mission Planner ``NAME,VALUE``) beside the Lua matrix, and a note
    saying which file to load: for a built-in frame ``FRAME_CLASS``/``FRAME_TYPE`` and the
    ``SERVOn_FUNCTION`` of each motor in ArduPilot's numbering (the Lua is then not needed);
    otherwise ``FRAME_CLASS = 15`` (scripting matrix), ``SCR_ENABLE = 1`` and the functions
    of the Lua's motors (motor_num i = ROSflight output i)."""
    lines = [f"# ArduPilot parameters, written by flightmix convert ({name})."]
    if frame is not None:
        lines += [
            f"# Built-in frame {frame.label}: load these (Mission Planner: Config > Full "
            "Parameter List > Load from file); the Lua matrix beside is not needed.",
            f"FRAME_CLASS,{frame.frame_class}",
            f"FRAME_TYPE,{frame.frame_type}",
        ]
        pairs = sorted((out, motor) for motor, out in enumerate(frame.outputs))
        note = (
            f"ArduPilot built-in frame {frame.label} (FRAME_CLASS {frame.frame_class}, "
            f"FRAME_TYPE {frame.frame_type}): load the .parm (motor mapping "
            + ", ".join(f"SERVO{out + 1} Motor{motor + 1}" for out, motor in pairs)
            + "); the Lua matrix is not needed"
        )
    else:
        lines += [
            f"# Not an ArduPilot built-in frame ({why}): fly the Lua scripting matrix beside",
            "# (in APM/scripts); these parameters select it and map its motors.",
            "FRAME_CLASS,15",
            "SCR_ENABLE,1",
        ]
        pairs = sorted((r.output, r.output) for r in rotors)
        note = (
            f"not an ArduPilot built-in frame ({why}): the Lua scripting matrix is what "
            "ArduPilot needs (FRAME_CLASS 15, SCR_ENABLE 1 in the .parm)"
        )
    lines += [f"SERVO{out + 1}_FUNCTION,{_servo_function(motor)}" for out, motor in pairs]
    return "\n".join(lines) + "\n", note


def _lua_text(name: str) -> str:
    """``name`` safe inside a Lua double-quoted string."""
    return "".join(c if c.isprintable() and c not in '"\\' else "_" for c in name)
