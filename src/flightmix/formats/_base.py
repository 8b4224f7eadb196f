"""What every format module shares: the result of reading and writing, and small text helpers.

A reader turns a text into a :class:`Read`: the :class:`~flightmix.design.Airframe`, what the
file held that the airframe cannot carry (``lost``), remarks (``warnings``) and values only a
writer of the same format can use again (``extras``, e.g. rosflight_sim's advance-ratio terms).
A writer turns an airframe into a :class:`Written`: the text and what the format cannot carry.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from flightmix.errors import FormatError, ParamError, located
from flightmix.model import Airframe, Rotor
from flightmix.params import real32_text

__all__ = [
    "NOMINAL_ARM_M",
    "Read",
    "Written",
    "clean",
    "fmt_float",
    "fmt_float32",
    "format_error",
    "lift_rotors",
    "upright",
]

#: Hub distance (m) given to rotors read from a format that states only proportions (Betaflight,
#: ArduPilot factors, a normalised ROSflight mixer): the same nominal size ``flightmix plot`` uses.
NOMINAL_ARM_M = 0.25
#: A thrust axis within this of ``(0, 0, -1)`` counts as upright.
UPRIGHT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Read:
    """An airframe read from a file, and what the file held that the airframe cannot carry.

    Attributes
    ----------
    airframe
        The vehicle, as :class:`~flightmix.design.Airframe` (not yet checked).
    lost
        One line per piece of information of the file that is not in ``airframe``.
    warnings
        Remarks made while reading (values normalised, keys ignored).
    extras
        Values of the file that only a writer of the same format uses again, by name.
    """

    airframe: Airframe
    lost: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    extras: Mapping[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Written:
    """A converted file: its ``text``, what of the airframe the format could not carry
    (``lost``) and remarks (``warnings``).

    ``companion`` is a second file the format needs beside the first, as ``(extension,
    text)``: it is written next to the output with that extension (ArduPilot's ``.parm`` of
    FRAME_CLASS/FRAME_TYPE and SERVOn_FUNCTION beside the Lua matrix). ``notes`` are what the
    user should know about the files (which of the two to load).
    """

    text: str
    lost: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    companion: tuple[str, str] | None = None
    notes: tuple[str, ...] = ()


def format_error(source: str, line: int | None, name: str, message: str) -> FormatError:
    """A one-line :class:`FormatError` ``source:line: name: message``.

    >>> str(format_error("q.params", 4, "CA_ROTOR0_PX", "expected a number, got 'x'"))
    "q.params:4: CA_ROTOR0_PX: expected a number, got 'x'"
    """
    return FormatError(located(source, line, f"{name}: {message}" if name else message))


def fmt_float(x: float, digits: int | None = None) -> str:
    """A float as text every reader takes for a float: shortest round-trip form with a decimal
    point (``1.0``, ``-0.99``, ``1.0e-05``), or ``digits`` decimals when given. A zero of either
    sign is written ``0.0`` (never ``-0.0``).

    >>> fmt_float(1), fmt_float(1e-5), fmt_float(-0.99), fmt_float(0.5, 3), fmt_float(-0.0)
    ('1.0', '1.0e-05', '-0.99', '0.500', '0.0')
    """
    value = float(x)
    if not math.isfinite(value):
        raise FormatError(f"not a finite number: {value!r}")
    value += 0.0  # -0.0 + 0.0 is +0.0
    if digits is not None:
        text = f"{value:.{digits}f}"
        return "0." + "0" * digits if text.lstrip("-").strip("0.") == "" else text
    return _with_point(repr(value))


def fmt_float32(x: float) -> str:
    """A float32 value (``x`` rounded to float32) as the shortest text that reads back as it,
    with a decimal point: ``0.15``, not ``0.150000005960464478``; ``25.0``; ``1.0e+20``.

    >>> fmt_float32(0.15000000596046448), fmt_float32(25), fmt_float32(1e20), fmt_float32(-0.0)
    ('0.15', '25.0', '1.0e+20', '0.0')
    """
    if not math.isfinite(float(x)):
        raise FormatError(f"not a finite number: {float(x)!r}")
    try:
        text = real32_text(x)
    except ParamError as exc:
        raise FormatError(str(exc)) from None
    return _with_point(text)


def clean(x: float, digits: int = 12) -> float:
    """``x`` rounded to ``digits`` significant digits, as the airframe model rounds positions
    computed from an arm and an angle: ``0.27500000000024194`` is ``0.275``, ``-0.0`` is
    ``0.0``. For values computed here (distances, angles) so that files carry no noise.

    >>> clean(0.27500000000024194), clean(29.999999999970903), clean(-0.0)
    (0.275, 30.0, 0.0)
    """
    value = float(x)
    if not math.isfinite(value) or value == 0.0:
        return value + 0.0
    return float(f"{value:.{digits}g}") + 0.0


def _with_point(text: str) -> str:
    """Python float text with a decimal point in the mantissa (``1`` -> ``1.0``)."""
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        return f"{mantissa}e{exponent}"
    return text if "." in text else text + ".0"


def lift_rotors(airframe: Airframe, lost: list[str], who: str) -> tuple[list[Rotor], list[Rotor]]:
    """The rotors a multirotor-only format can carry, by output: upright ones, and tilted ones
    thrusting mostly upward (their tilt is added to ``lost``); the others (pushers, pullers)
    are left out and added to ``lost`` too. Returns ``(lift, left_out)``."""
    lift: list[Rotor] = []
    tilted: list[Rotor] = []
    dropped: list[Rotor] = []
    for r in sorted(airframe.rotors, key=lambda r: r.output):
        if upright(r.axis):
            lift.append(r)
        elif r.axis[2] <= -0.5:
            lift.append(r)
            tilted.append(r)
        else:
            dropped.append(r)
    if tilted:
        shown = ", ".join(f"output {r.output}" for r in tilted)
        lost.append(f"rotor tilt ({shown}): {who} has every rotor thrusting along -z")
    if dropped:
        shown = ", ".join(f"output {r.output} axis {list(r.axis)}" for r in dropped)
        lost.append(f"rotors not lifting ({shown}): left out, {who} has lift rotors only")
    return lift, dropped


def upright(axis: tuple[float, float, float]) -> bool:
    """Whether a unit thrust axis points straight up, ``(0, 0, -1)`` (within 1e-6)."""
    return (
        abs(axis[0]) <= UPRIGHT_TOLERANCE
        and abs(axis[1]) <= UPRIGHT_TOLERANCE
        and abs(axis[2] + 1.0) <= UPRIGHT_TOLERANCE
    )
