"""The board's parameter schema: the single source of parameter names, types and defaults.

The schema is read from ``data/parameters.tsv``, the list of all 333 parameters printed by the
ROSflight firmware (id, name, type, default as float32 printed with ``%.9g``). Everything else in
flightmix (defaults, type codes in files, the checks) derives from it.

Types follow the MAVLink parameter types that rosflight_io writes in parameter files:
``6`` = INT32 and ``9`` = REAL32.

>>> SCHEMA["PRIMARY_MIXER"]
ParamSpec(id=315, name='PRIMARY_MIXER', kind='int', default=255)
>>> SCHEMA["PRI_MIXER_2_0"].type_code
9
>>> len(SCHEMA)
333
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from typing import Literal

import numpy as np

from flightmix.errors import ParamError
from flightmix.textio import clip, close_matches

ParamKind = Literal["int", "float"]
ParamValue = int | float

#: MAVLink parameter type codes used in rosflight_io parameter files.
TYPE_CODES: Mapping[ParamKind, int] = {"int": 6, "float": 9}
KIND_OF_CODE: Mapping[int, ParamKind] = {6: "int", 9: "float"}

#: Longest parameter name the firmware stores.
MAX_NAME_LENGTH = 16

INT32_MIN = -(2**31)
INT32_MAX = 2**31 - 1
FLOAT32_MAX = float(np.finfo(np.float32).max)

N_INPUTS = 10
N_MIXER_OUTPUTS = 10
N_OUTPUTS = 14


@dataclass(frozen=True, slots=True)
class ParamSpec:
    """One board parameter: firmware id, name, kind (``"int"`` or ``"float"``) and default."""

    id: int
    name: str
    kind: ParamKind
    default: ParamValue

    @property
    def type_code(self) -> int:
        """The MAVLink type code of this parameter in files (6 INT32, 9 REAL32)."""
        return TYPE_CODES[self.kind]


def _load_schema() -> dict[str, ParamSpec]:
    text = resources.files("flightmix.params").joinpath("data/parameters.tsv").read_text("utf-8")
    specs: dict[str, ParamSpec] = {}
    for line in text.splitlines()[1:]:
        if not line.strip():
            continue
        pid, name, kind, default = line.split("\t")
        if kind == "int":
            specs[name] = ParamSpec(int(pid), name, "int", int(default))
        else:
            specs[name] = ParamSpec(int(pid), name, "float", to_float32(float(default)))
    return specs


def to_float32(x: float) -> float:
    """Round ``x`` to the nearest float32 and return it as a Python float.

    >>> to_float32(0.1)
    0.10000000149011612
    """
    return float(np.float32(x))


#: Every parameter of the board, by name, in firmware id order.
SCHEMA: Mapping[str, ParamSpec] = _load_schema()


def mixer_param(prefix: Literal["PRI", "SEC"], row: int, col: int) -> str:
    """Name of mixer matrix entry U[row][col]: ``row`` is the input, ``col`` the output.

    >>> mixer_param("PRI", 2, 0)
    'PRI_MIXER_2_0'
    """
    return f"{prefix}_MIXER_{row}_{col}"


def output_type_param(output: int) -> str:
    """Name of the header parameter holding the type of mixer output ``output``."""
    return f"PRI_MIXER_OUT_{output}"


def pwm_rate_param(output: int) -> str:
    """Name of the header parameter holding the PWM rate (Hz) of mixer output ``output``."""
    return f"PRI_MIXER_PWM_{output}"


def coerce_value(kind: ParamKind, value: object) -> ParamValue:
    """Convert ``value`` to a parameter value of ``kind``, or raise :class:`ParamError`.

    Integers must be whole numbers that fit in int32 (``4.0`` is accepted as ``4``; ``4.2``,
    ``True`` and text are not). Floats must be finite numbers that fit in float32; they are rounded
    to float32, as the board stores them. Strings are parsed as numbers, so values typed on a
    command line work the same as values in a file.

    The message of the error has no location: callers prefix the file, line and parameter.

    >>> coerce_value("int", "3")
    3
    >>> coerce_value("float", 0.15)
    0.15000000596046448
    >>> coerce_value("int", 4.2)
    Traceback (most recent call last):
    ...
    flightmix.errors.ParamError: expected an integer, got 4.2
    """
    if isinstance(value, bool) or value is None:
        raise ParamError(f"expected {'an integer' if kind == 'int' else 'a number'}, got {value!r}")
    if isinstance(value, str):
        value = _parse_number(kind, value)
    if isinstance(value, np.generic):
        value = value.item()
    if kind == "int":
        if isinstance(value, float):
            if not value.is_integer():
                raise ParamError(f"expected an integer, got {value!r}")
            value = int(value)
        if not isinstance(value, int):
            raise ParamError(f"expected an integer, got {value!r}")
        if not INT32_MIN <= value <= INT32_MAX:
            raise ParamError(f"expected an integer that fits in int32, got {short(value)}")
        return value
    if not isinstance(value, int | float):
        raise ParamError(f"expected a number, got {value!r}")
    try:
        x = float(value)
    except OverflowError:
        raise ParamError(f"expected a number that fits in float32, got {short(value)}") from None
    if not math.isfinite(x):
        raise ParamError(f"expected a finite number, got {value!r}")
    # Overflow is decided by float32 rounding, not by comparing with FLT_MAX: the 16-digit text the
    # saver writes for FLT_MAX (3.402823466385289e+38) is a double slightly above FLT_MAX that still
    # rounds to it.
    with np.errstate(over="ignore"):
        f = to_float32(x)
    if not math.isfinite(f):
        raise ParamError(f"expected a number that fits in float32, got {value!r}")
    return f


def _parse_number(kind: ParamKind, text: str) -> int | float | str:
    s = text.strip()
    if "_" in s:  # Python accepts 1_000; parameter files and the board do not
        what = "an integer" if kind == "int" else "a number"
        raise ParamError(f"expected {what}, got {short(text)}")
    try:
        return int(s)
    except ValueError:
        pass
    try:
        x = float(s)
    except ValueError:
        raise ParamError(
            f"expected {'an integer' if kind == 'int' else 'a number'}, got {short(text)}"
        ) from None
    return x


def short(value: object, limit: int = 40) -> str:
    """``repr(value)``, cut to ``limit`` characters for one-line messages.

    >>> short("x" * 100)
    "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx..."
    """
    return clip(repr(value), limit)


def spec_of(name: str) -> ParamSpec:
    """The spec of board parameter ``name``; :class:`ParamError` naming it if it does not exist."""
    try:
        return SCHEMA[name]
    except KeyError:
        hint = _close_names(name)
        extra = f" (did you mean {hint}?)" if hint else ""
        raise ParamError(f"{name}: the board has no parameter of that name{extra}") from None


def _close_names(name: object) -> str:
    if not isinstance(name, str):
        return ""
    close = close_matches(name.upper(), SCHEMA, n=3, cutoff=0.75)
    return " or ".join(close)
