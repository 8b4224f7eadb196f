"""Betaflight's custom motor mixer: ``mmix`` lines of the CLI (as ``diff all`` prints them).

``mmix <index> <throttle> <roll> <pitch> <yaw>`` sets motor ``index + 1``; ``mmix reset`` clears
the table; the firmware stops at the first motor with throttle 0 (``mixer_init.c``,
``mixerConfigureOutput``). The ``mmix`` table counts only with ``mixer CUSTOM``; with a built-in
``mixer QUADX`` (``HEX6X``, ...) the firmware flies its own table (:data:`BUILTIN`), and a
``diff`` with no ``mixer`` line has the default, ``QUADX``. Signs, from Betaflight's own QUADX
table (``REAR_R {1, -1, 1, -1}``, ``FRONT_R {1, -1, -1, 1}``): roll is positive on the left
motors (+1 for a motor that rolls the vehicle right when it speeds up), pitch positive on the
rear motors (Betaflight's pitch is
positive nose **down**, the opposite of NED +Qy), yaw positive on the CCW motors (seen from
above) when ``yaw_motors_reversed = OFF`` (the default; ``ON`` reverses every spin). Motor i is
output i (resource remapping is not read). The mixer is a proportion table; Betaflight scales
the roll/pitch/yaw mix at run time so that its spread across motors is at most 1 (``mixer.c``,
``applyMixerAdjustment``: divided by ``motorMixRange`` when above 1).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightmix.errors import FormatError, located
from flightmix.formats._base import Read, Written, fmt_float
from flightmix.formats._factors import airframe_from_factors, mixer_factors
from flightmix.model import Airframe

__all__ = ["BUILTIN", "DEFAULT_MIXER", "NOT_READ", "looks_like", "read", "write"]

_HEX_S = 0.866025
_OCT_S = 0.707107
_OCT_T = 0.414178
_Y6_R, _Y6_F = 1.333333, 0.666667
#: Betaflight's built-in motor tables (``src/main/flight/mixer_init.c``, ``mixers[]``, by the CLI
#: names of ``src/main/cli/cli.c`` ``mixerNames``): throttle, roll, pitch, yaw per motor, in
#: Betaflight's signs. ``HEX6`` is the firmware's ``mixerHex6P``.
BUILTIN: Mapping[str, tuple[tuple[float, float, float, float], ...]] = {
    "QUADX": ((1, -1, 1, -1), (1, -1, -1, 1), (1, 1, 1, 1), (1, 1, -1, -1)),
    "QUADP": ((1, 0, 1, -1), (1, -1, 0, 1), (1, 1, 0, 1), (1, 0, -1, -1)),
    "QUADX1234": ((1, 1, -1, -1), (1, -1, -1, 1), (1, -1, 1, -1), (1, 1, 1, 1)),
    "HEX6X": (
        (1, -0.5, _HEX_S, 1), (1, -0.5, -_HEX_S, 1), (1, 0.5, _HEX_S, -1),
        (1, 0.5, -_HEX_S, -1), (1, -1, 0, -1), (1, 1, 0, 1),
    ),
    "HEX6": (
        (1, -_HEX_S, 0.5, 1), (1, -_HEX_S, -0.5, -1), (1, _HEX_S, 0.5, 1),
        (1, _HEX_S, -0.5, -1), (1, 0, -1, 1), (1, 0, 1, -1),
    ),
    "Y6": (
        (1, 0, _Y6_R, 1), (1, -1, -_Y6_F, -1), (1, 1, -_Y6_F, -1),
        (1, 0, _Y6_R, -1), (1, -1, -_Y6_F, 1), (1, 1, -_Y6_F, 1),
    ),
    "OCTOX8": (
        (1, -1, 1, -1), (1, -1, -1, 1), (1, 1, 1, 1), (1, 1, -1, -1),
        (1, -1, 1, 1), (1, -1, -1, -1), (1, 1, 1, -1), (1, 1, -1, 1),
    ),
    "OCTOX8P": (
        (1, 0, 1, -1), (1, -1, 0, 1), (1, 1, 0, 1), (1, 0, -1, -1),
        (1, 0, 1, 1), (1, -1, 0, -1), (1, 1, 0, -1), (1, 0, -1, 1),
    ),
    "OCTOFLATP": (
        (1, _OCT_S, -_OCT_S, 1), (1, -_OCT_S, -_OCT_S, 1), (1, -_OCT_S, _OCT_S, 1),
        (1, _OCT_S, _OCT_S, 1), (1, 0, -1, -1), (1, -1, 0, -1), (1, 0, 1, -1), (1, 1, 0, -1),
    ),
    "OCTOFLATX": (
        (1, 1, -_OCT_T, 1), (1, -_OCT_T, -1, 1), (1, -1, _OCT_T, 1), (1, _OCT_T, 1, 1),
        (1, _OCT_T, -1, -1), (1, -1, -_OCT_T, -1), (1, -_OCT_T, 1, -1), (1, 1, _OCT_T, -1),
    ),
    "VTAIL4": ((1, -0.58, 0.58, 1), (1, -0.46, -0.39, -0.5), (1, 0.58, 0.58, -1),
               (1, 0.46, -0.39, 0.5)),
    "ATAIL4": ((1, -0.58, 0.58, -1), (1, -0.46, -0.39, 0.5), (1, 0.58, 0.58, 1),
               (1, 0.46, -0.39, -0.5)),
}  # fmt: skip
#: Built-in mixers flightmix does not read, and why (Betaflight's other ``mixerNames``).
NOT_READ: Mapping[str, str] = {
    **{
        name: "it steers with servos (a motor-and-servo mixer flightmix does not read)"
        for name in (
            "TRI", "BI", "GIMBAL", "FLYING_WING", "AIRPLANE", "HELI_120_CCPM", "HELI_90_DEG",
            "PPM_TO_SERVO", "DUALCOPTER", "SINGLECOPTER", "CUSTOMAIRPLANE", "CUSTOMTRI",
        )
    },
    "Y4": "its table gives motors 2 and 4 no yaw factor, so their spins cannot be told",
    "HEX6H": "its table gives motors 5 and 6 throttle only, so their spins cannot be told",
    "CUSTOM": "it takes the mmix lines, and the file has none",
}  # fmt: skip
_CUSTOM = ("CUSTOM", "CUSTOMAIRPLANE", "CUSTOMTRI")
#: The mixer Betaflight uses when ``diff`` prints no ``mixer`` line (the default).
DEFAULT_MIXER = "QUADX"
_HEADER_RE = re.compile(
    r"^\s*#\s*(?:diff|dump)(?:\s+all)?\s*$|^\s*#\s*Betaflight\s*/", re.IGNORECASE | re.MULTILINE
)
_MMIX_RE = re.compile(r"^\s*mmix\s+(.*?)\s*$", re.IGNORECASE)
_MIXER_RE = re.compile(r"^\s*mixer\s+(\S+)\s*$", re.IGNORECASE)
_YAW_REV_RE = re.compile(r"^\s*set\s+yaw_motors_reversed\s*=\s*(\S+)\s*$", re.IGNORECASE)
_DIGITS = 6


def looks_like(text: str) -> bool:
    """Whether ``text`` is a Betaflight CLI dump or mixer snippet: an ``mmix`` line, a
    ``mixer NAME`` line with one of Betaflight's mixer names, or the ``# diff all`` /
    ``# Betaflight / TARGET`` header lines ``diff`` and ``dump`` print."""
    names = set(BUILTIN) | set(NOT_READ)
    for raw in text.splitlines():
        line = raw.split("#", 1)[0]
        if _MMIX_RE.match(line):
            return True
        m = _MIXER_RE.match(line)
        if m and m.group(1).upper() in names:
            return True
    return bool(_HEADER_RE.search(text))


def _to_flightmix(row: tuple[float, float, float, float], reversed_yaw: bool) -> list[float]:
    thr, roll, pitch, yaw = row
    return [thr, roll, -pitch, -yaw if reversed_yaw else yaw]


#: A motor's ``(throttle, roll, pitch, yaw)`` factors and the line they were read from.
_MmixRows = dict[int, tuple[tuple[float, float, float, float], int]]


@dataclass(frozen=True)
class _Dump:
    """What a dump says of the motor mixer: its ``mmix`` rows (by motor index), its ``mixer``
    line (the name in upper case, the line), and ``yaw_motors_reversed``."""

    rows: _MmixRows
    mixer: tuple[str, int] | None
    reversed_yaw: bool


def read(text: str, source: str, default_name: str) -> Read:
    """Read ``mmix`` lines (or a built-in ``mixer`` name) of a Betaflight CLI dump.

    Raises
    ------
    FormatError
        A malformed ``mmix`` line, motors not numbered 0..n-1, no mixer at all; one line naming
        file, line and field.
    """
    dump = _scanned(text, source)
    lost = [
        "output mapping: Betaflight motor i is taken as output i (resource remapping is not read)",
        "sizes, motor and propeller constants, battery and mass: not in a mixer "
        "(nominal 0.25 m arms and firmware-default motors and propellers)",
    ]
    warnings: list[str] = []
    mixer = dump.mixer
    custom = mixer is None or mixer[0] in _CUSTOM
    if mixer is not None and not custom and dump.rows:
        first = min(line for _, line in dump.rows.values())
        warnings.append(
            f"{located(source, first, 'mmix')}: ignored: with mixer {mixer[0]} Betaflight "
            "flies its built-in table (the mmix lines count only with mixer CUSTOM)"
        )
    if dump.rows and custom:
        table, where = _custom_table(dump.rows, source)
    else:
        table, where = _named_table(text, source, mixer, lost)
    factors = np.array([_to_flightmix(r, dump.reversed_yaw) for r in table], dtype=np.float64)
    af = airframe_from_factors(default_name, list(range(len(table))), factors, where, source=source)
    return Read(af, lost=tuple(lost), warnings=tuple(warnings))


def _scanned(text: str, source: str) -> _Dump:
    """The dump's ``mixer``, ``yaw_motors_reversed`` and ``mmix`` lines (``mmix reset`` clears
    the rows read so far); other lines are skipped.

    Raises
    ------
    FormatError
        A malformed line of those.
    """
    rows: _MmixRows = {}
    mixer: tuple[str, int] | None = None
    reversed_yaw = False
    for n, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0]
        if m := _MIXER_RE.match(line):
            mixer = (m.group(1).upper(), n)
            continue
        if m := _YAW_REV_RE.match(line):
            value = m.group(1).upper()
            if value not in ("ON", "OFF"):
                raise FormatError(
                    located(source, n, f"yaw_motors_reversed: expected ON or OFF, got {value!r}")
                )
            reversed_yaw = value == "ON"
            continue
        m = _MMIX_RE.match(line)
        if not m:
            continue
        args = m.group(1).split()
        if [a.lower() for a in args] == ["reset"]:
            rows.clear()
            continue
        index, values = _mmix_row(args, source, n)
        rows[index] = (values, n)
    return _Dump(rows, mixer, reversed_yaw)


def _mmix_row(
    args: list[str], source: str, n: int
) -> tuple[int, tuple[float, float, float, float]]:
    """``mmix INDEX THROTTLE ROLL PITCH YAW`` (``args``, on line ``n``): the index and factors.

    Raises
    ------
    FormatError
        Not five values, an index outside 0..9, a value that is not a finite number.
    """
    if len(args) != 5:
        raise FormatError(
            located(
                source,
                n,
                f"mmix: expected 'mmix INDEX THROTTLE ROLL PITCH YAW', got {len(args)} values",
            )
        )
    if not args[0].isdigit() or int(args[0]) > 9:
        raise FormatError(
            located(source, n, f"mmix index: expected a motor index 0..9, got {args[0]!r}")
        )
    values = []
    for label, a in zip(("throttle", "roll", "pitch", "yaw"), args[1:], strict=True):
        try:
            values.append(float(a))
        except ValueError:
            raise FormatError(
                located(source, n, f"mmix {args[0]} {label}: expected a number, got {a!r}")
            ) from None
        if not np.isfinite(values[-1]):
            raise FormatError(
                located(source, n, f"mmix {args[0]} {label}: expected a finite number")
            )
    return int(args[0]), (values[0], values[1], values[2], values[3])


def _custom_table(
    rows: _MmixRows, source: str
) -> tuple[list[tuple[float, float, float, float]], list[str]]:
    """The ``mmix`` rows as Betaflight flies them (motors 0..n-1 up to the first with throttle 0
    or missing) and where each was read.

    Raises
    ------
    FormatError
        A row past where Betaflight stops.
    """
    count = 0
    while count in rows and rows[count][0][0] != 0.0:
        count += 1
    extra = sorted(k for k in rows if k >= count)
    if extra:
        k = extra[0]
        raise FormatError(
            located(
                source,
                rows[k][1],
                f"mmix {k}: Betaflight stops at the first motor with "
                f"throttle 0 or missing index ({count}): motors must be 0..n-1 with "
                "throttle > 0",
            )
        )
    table = [rows[i][0] for i in range(count)]
    where = [located(source, rows[i][1], f"mmix {i}") for i in range(count)]
    return table, where


def _named_table(
    text: str, source: str, mixer: tuple[str, int] | None, lost: list[str]
) -> tuple[list[tuple[float, float, float, float]], list[str]]:
    """The built-in table of the dump's ``mixer`` line (or of the default mixer, when a dump
    has none) and where each row comes from; what that reading loses is added to ``lost``.

    Raises
    ------
    FormatError
        A mixer flightmix does not read, or no mixer at all.
    """
    if mixer is not None and mixer[0] in BUILTIN:
        table = list(BUILTIN[mixer[0]])
        where = [
            located(source, mixer[1], f"mixer {mixer[0]} motor {i + 1}") for i in range(len(table))
        ]
        lost.append(f"mixer {mixer[0]}: read as Betaflight's built-in table (mixer_init.c)")
        return table, where
    if mixer is not None:
        why = NOT_READ.get(mixer[0], "Betaflight has no mixer of that name")
        raise FormatError(
            located(
                source,
                mixer[1],
                f"mixer: {mixer[0]} is not read by flightmix: {why} (built-in tables read: "
                f"{', '.join(BUILTIN)})",
            )
        )
    if _HEADER_RE.search(text):
        table = list(BUILTIN[DEFAULT_MIXER])
        where = [located(source, None, f"mixer {DEFAULT_MIXER} motor {i + 1}") for i in range(4)]
        lost.append(
            f"mixer: the dump has no mixer line (diff prints it only when it is not the "
            f"default): read as Betaflight's default, {DEFAULT_MIXER}"
        )
        return table, where
    raise FormatError(located(source, None, "mmix: no motor mixer lines (mmix ...) found"))


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """Write the airframe's lift rotors as Betaflight ``mmix`` lines (``mixer CUSTOM``).

    Raises
    ------
    FormatError
        No lift rotor, or lift rotors not on outputs 0..n-1 (Betaflight motor i is output i).
    """
    lost: list[str] = []
    rotors, factors = mixer_factors(airframe, lost, "Betaflight")
    outputs = [r.output for r in rotors]
    if outputs != list(range(len(rotors))):
        raise FormatError(
            f"{airframe.name}: rotors[*].output: Betaflight's motor i is output i, but the lift "
            f"rotors are on outputs {outputs}; put them on outputs 0..{len(rotors) - 1}"
        )
    lines = [
        f"# Betaflight custom motor mixer, written by flightmix convert ({airframe.name}).",
        "# mmix INDEX THROTTLE ROLL PITCH YAW: pitch positive nose down, yaw + on CCW motors.",
        "mixer CUSTOM",
        "set yaw_motors_reversed = OFF",
        "mmix reset",
    ]
    for i, (thr, roll, pitch, yaw) in enumerate(factors):
        values = (thr, roll, -pitch, yaw)
        lines.append(f"mmix {i} " + " ".join(fmt_float(v, _DIGITS) for v in values))
    lines.append("save")
    return Written("\n".join(lines) + "\n", lost=tuple(lost))
