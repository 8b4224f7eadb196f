"""The arguments of the firmware mixer's calls, checked and put in the form its kernel takes:
the RC override, aux commands, commands (one or a batch) and per-row flags and values.

Bad input raises :class:`~flightmix.errors.MixerError` (or
:class:`~flightmix.errors.ArgumentTypeError`) with one line naming the argument.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TypeAlias

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import ArgumentTypeError, MixerError
from flightmix.firmware import _kernel as k
from flightmix.firmware._tables import OutputType
from flightmix.params import FLOAT32_MAX, N_INPUTS, N_OUTPUTS, short

__all__ = [
    "OVERRIDE_NAMES",
    "AuxLike",
    "OverrideLike",
    "armed_flag",
    "command_matrix",
    "command_vector",
    "finite_number",
    "parse_aux",
    "parse_override",
    "per_row_flag",
    "per_row_float",
    "per_row_override",
]

#: Names accepted for the RC override, with the firmware bitfield they stand for.
OVERRIDE_NAMES: Mapping[str, int] = {
    "none": 0x000,
    "attitude": 0x001,
    "throttle": 0x002,
    "both": 0x003,
}
OverrideLike: TypeAlias = int | str
AuxLike: TypeAlias = (
    Sequence[tuple[str | OutputType, float] | None] | Mapping[int, tuple[str | OutputType, float]]
)


def parse_override(value: OverrideLike) -> int:
    """The RC override bitfield for ``value``: an int 0..1023 or none/attitude/throttle/both.

    >>> parse_override("attitude"), parse_override(0x222), parse_override("1023")
    (1, 546, 1023)
    """
    if isinstance(value, bool):
        raise MixerError(
            f"override: expected none, attitude, throttle, both or 0..1023, got {value}"
        )
    if isinstance(value, str):
        key = value.strip().lower()
        if key in OVERRIDE_NAMES:
            return OVERRIDE_NAMES[key]
        try:
            value = int(key, 0)
        except ValueError:
            raise MixerError(
                f"override: expected none, attitude, throttle, both or 0..1023, got {value!r}"
            ) from None
    if isinstance(value, float) and float(value).is_integer():
        value = int(value)
    if not isinstance(value, int | np.integer) or not 0 <= int(value) <= 0x3FF:
        raise MixerError(
            f"override: expected none, attitude, throttle, both or 0..1023, got {value!r}"
        )
    return int(value)


def parse_aux(aux: AuxLike | None) -> tuple[NDArray[np.int8], NDArray[np.float32]]:
    """Aux commands as (types (14,) int8, values (14,) float32) arrays.

    ``aux`` is a sequence of up to 14 ``(type, value)`` pairs (or ``None`` for "no command"),
    one per output channel, or a mapping channel -> ``(type, value)``. Types are ``aux``,
    ``servo`` or ``motor`` (or the firmware's ``AUX``, ``S``, ``M``).

    >>> t, v = parse_aux({4: ("servo", 0.3), 12: ("motor", 0.25)})
    >>> t[4], float(v[4]), t[12], t[0]
    (np.int8(1), 0.30000001192092896, np.int8(2), np.int8(0))
    """
    types = np.zeros(N_OUTPUTS, dtype=np.int8)
    values = np.zeros(N_OUTPUTS, dtype=np.float32)
    if aux is None:
        return types, values
    if isinstance(aux, Mapping):
        items = list(aux.items())
    elif isinstance(aux, str | bytes) or not isinstance(aux, Sequence):
        raise ArgumentTypeError(
            "aux: expected a sequence of (type, value) pairs or a mapping channel -> "
            f"(type, value), got {type(aux).__name__}"
        )
    else:
        if len(aux) > N_OUTPUTS:
            raise MixerError(f"aux: at most {N_OUTPUTS} commands (one per output), got {len(aux)}")
        items = [(i, a) for i, a in enumerate(aux) if a is not None]
    for channel, command in items:
        if isinstance(channel, bool) or not isinstance(channel, int | np.integer):
            raise MixerError(f"aux: channel must be an integer 0..13, got {channel!r}")
        if not 0 <= int(channel) < N_OUTPUTS:
            raise MixerError(f"aux: channel must be 0..13, got {channel}")
        try:
            kind, value = command
        except (TypeError, ValueError):
            raise MixerError(
                f"aux channel {channel}: expected a (type, value) pair, got {command!r}"
            ) from None
        try:
            t = kind if isinstance(kind, OutputType) else OutputType.parse(str(kind))
        except ValueError:
            raise MixerError(
                f"aux channel {channel}: type must be aux, servo or motor, got {kind!r}"
            ) from None
        if t == OutputType.GPIO:
            raise MixerError(f"aux channel {channel}: type must be aux, servo or motor, got gpio")
        try:
            x = float(value)
        except OverflowError:  # an integer past any float
            x = math.inf
        except (TypeError, ValueError):
            raise MixerError(
                f"aux channel {channel}: value must be a number, got {short(value)}"
            ) from None
        if not abs(x) <= FLOAT32_MAX:
            raise MixerError(
                f"aux channel {channel}: value must be a finite number that fits in float32, "
                f"got {short(value)}"
            )
        types[int(channel)] = int(t)
        values[int(channel)] = np.float32(x)
    return types, values


def finite_number(x: object, name: str, *, positive: bool = False) -> float:
    """``x`` as a float that fits in float32 (and is > 0 if ``positive``), else MixerError."""
    try:
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError):
        raise MixerError(f"{name}: expected a number, got {short(x)}") from None
    if not abs(v) <= FLOAT32_MAX:
        raise MixerError(f"{name}: expected a finite number that fits in float32, got {short(x)}")
    if positive and not v > 0:
        raise MixerError(f"{name}: expected a positive number, got {short(x)}")
    return v


def command_vector(u: ArrayLike) -> NDArray[np.float64]:
    """One command as a (1, 6) or (1, 10) float64 array; the kernel checks the values."""
    try:
        a = np.array((u,), dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MixerError(f"command: expected 6 or 10 numbers, got {short(u)}") from None
    if a.ndim != 2 or a.shape[1] not in (6, N_INPUTS):
        shape = np.shape(u)
        raise MixerError(
            f"command: expected 6 or 10 values (Fx, Fy, Fz, Qx, Qy, Qz[, u6..u9]), "
            f"got shape {shape}"
        )
    return a


def command_matrix(commands: ArrayLike) -> NDArray[np.floating]:
    """Commands as a C-contiguous float32 or float64 (N, 6|10) array; the kernel checks the
    values (and rounds them to float32) without copying a float array."""
    try:
        a = np.asarray(commands)
    except (TypeError, ValueError):
        raise MixerError("commands: expected an (N, 6) or (N, 10) array of numbers") from None
    if a.ndim != 2 or a.shape[1] not in (6, N_INPUTS):
        raise MixerError(f"commands: expected shape (N, 6) or (N, 10), got {a.shape}")
    if a.dtype.kind not in "iuf" or a.dtype == np.float16:
        raise MixerError(f"commands: expected real numbers, got dtype {a.dtype}")
    if a.dtype in (np.float32, np.float64) and a.flags.c_contiguous:
        return a
    return np.ascontiguousarray(a, dtype=np.float64)


def per_row_override(override: object, n: int) -> NDArray[np.int8]:
    """The kernel's matrix index for one override, or one per command."""
    if isinstance(override, int | str | float | np.integer | np.floating):
        return np.array([k.matrix_index(parse_override(override))], dtype=np.int8)  # type: ignore[arg-type]
    a = np.asarray(override)
    if a.shape != (n,):
        raise MixerError(f"override: expected one value or {n} (one per command), got {a.shape}")
    if a.dtype.kind in "USO":
        bits = np.array([parse_override(str(x)) for x in a], dtype=np.int32)
    elif a.dtype.kind in "iuf":
        if a.dtype.kind == "f" and not np.array_equal(a, np.round(a)):
            raise MixerError("override: per-command values must be integers 0..1023")
        if a.size and (a.min() < 0 or a.max() > 0x3FF):
            raise MixerError("override: per-command values must be integers 0..1023")
        bits = a.astype(np.int32)
    else:
        raise MixerError(f"override: per-command values must be integers 0..1023, got {a.dtype}")
    thr = (bits & k.THROTTLE_OVERRIDE_MASK) != 0
    att = (bits & k.ATTITUDE_OVERRIDE_MASK) != 0
    index: NDArray[np.int8] = (thr.astype(np.int8) | (att.astype(np.int8) << 1)).astype(np.int8)
    return index


def armed_flag(flag: object) -> bool:
    """One armed flag: a bool or 0/1 (anything else is a mistake, not 'truthy')."""
    if isinstance(flag, bool | np.bool_):
        return bool(flag)
    if isinstance(flag, int | np.integer) and int(flag) in (0, 1):
        return bool(flag)
    raise MixerError(f"armed: expected True/False (or 1/0), got {short(flag)}")


def per_row_flag(flag: object, n: int) -> NDArray[np.uint8]:
    if np.ndim(flag) == 0:  # type: ignore[arg-type]
        return np.array([1 if armed_flag(flag) else 0], dtype=np.uint8)
    a = np.asarray(flag)
    if a.shape != (n,):
        raise MixerError(f"armed: expected one value or {n} (one per command), got {a.shape}")
    if a.dtype != np.bool_ and not (a.dtype.kind in "iu" and np.isin(a, (0, 1)).all()):
        raise MixerError("armed: per-command values must be booleans or 0/1")
    return a.astype(np.uint8)


def per_row_float(x: object, n: int, name: str) -> NDArray[np.float32]:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError, OverflowError):
        raise MixerError(
            f"{name}: expected one number or {n} (one per command), got {short(x)}"
        ) from None
    if a.shape != (n,):
        raise MixerError(f"{name}: expected one value or {n} (one per command), got {a.shape}")
    if not (np.abs(a) <= FLOAT32_MAX).all():
        row = int(np.argmin(np.abs(a) <= FLOAT32_MAX))
        raise MixerError(
            f"{name}: row {row}: expected a finite number that fits in float32, got {a[row]!r}"
        )
    return a.astype(np.float32)
