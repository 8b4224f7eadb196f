"""The columns of a command log checked and turned into a
:class:`~flightmix.logs._commands.CommandLog` chunk, alike for every format: known names, numbers
within float32, overrides 0..1023 (or their names) and armed flags; a bad value raises the
one-line error naming file, row and column.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import CommandFileError, MixerError
from flightmix.firmware import INPUT_LABELS, parse_override
from flightmix.logs._commands import (
    _FALSE,
    _TRUE,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    CommandLog,
)
from flightmix.params import FLOAT32_MAX, short

__all__ = ["bad_row", "check_columns", "log_from_columns"]


def check_columns(columns: list[str], source: str) -> None:
    """The columns of a binary log (any order): known names, Fx..Qz present."""
    known = set(REQUIRED_COLUMNS) | set(OPTIONAL_COLUMNS)
    for c in columns:
        if c not in known:
            raise CommandFileError(
                f"{source}: unknown column {c!r}: expected {','.join(REQUIRED_COLUMNS)} and "
                f"optionally {','.join(OPTIONAL_COLUMNS)}"
            )
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise CommandFileError(f"{source}: missing column(s) {', '.join(missing)}")


def bad_row(source: str, row: int, column: str, message: str) -> CommandFileError:
    return CommandFileError(f"{source}: row {row}: {column}: {message}")


def _numbers(values: NDArray[Any], column: str, source: str, first_row: int) -> NDArray[Any]:
    """A numeric column as float32 or float64, every value finite and within float32."""
    if values.dtype.kind not in "iuf" or values.dtype == np.float16:
        raise CommandFileError(f"{source}: {column}: expected numbers, got {values.dtype}")
    a = values if values.dtype.kind == "f" else values.astype(np.float64)
    ok = np.abs(a) <= FLOAT32_MAX
    if not ok.all():
        r = int(np.argmin(ok))
        x = float(a[r])
        what = "a finite number" if not np.isfinite(x) else "a number that fits in float32"
        raise bad_row(source, first_row + r, column, f"expected {what}, got {x!r}")
    return a


def _texts(values: NDArray[Any]) -> tuple[list[str], NDArray[np.intp]]:
    """The distinct values of a text column (stripped, lower case) and each row's index."""
    uniq, inverse = np.unique(values, return_inverse=True)
    texts = [
        (x.decode("utf-8", "replace") if isinstance(x, bytes) else str(x)).strip().lower()
        for x in uniq.tolist()
    ]
    return texts, inverse.reshape(-1)


def _overrides(values: NDArray[Any], source: str, first_row: int) -> NDArray[np.int32]:
    if values.dtype.kind in "USO":
        texts, inverse = _texts(values)
        bits = np.empty(len(texts), dtype=np.int32)
        for i, t in enumerate(texts):
            try:
                bits[i] = parse_override(t)
            except MixerError as exc:
                r = int(np.argmax(inverse == i))
                raise CommandFileError(f"{source}: row {first_row + r}: {exc}") from None
        return bits[inverse]
    if values.dtype.kind not in "iuf":
        raise CommandFileError(f"{source}: override: expected integers 0..1023, got {values.dtype}")
    ok = (values >= 0) & (values <= 0x3FF) & (values == np.round(values))
    if not ok.all():
        r = int(np.argmin(ok))
        raise bad_row(
            source, first_row + r, "override", f"expected an integer 0..1023, got {values[r]!r}"
        )
    return values.astype(np.int32)


def _armed(values: NDArray[Any], source: str, first_row: int) -> NDArray[np.bool_]:
    if values.dtype == np.bool_:
        return values
    if values.dtype.kind in "USO":
        texts, inverse = _texts(values)
        flags = np.empty(len(texts), dtype=np.bool_)
        for i, t in enumerate(texts):
            if t not in _TRUE and t not in _FALSE:
                r = int(np.argmax(inverse == i))
                raise bad_row(
                    source, first_row + r, "armed", f"expected 1/0 or true/false, got {short(t)}"
                )
            flags[i] = t in _TRUE
        return flags[inverse]
    if values.dtype.kind not in "iuf":
        raise CommandFileError(f"{source}: armed: expected booleans or 0/1, got {values.dtype}")
    ok = (values == 0) | (values == 1)
    if not ok.all():
        r = int(np.argmin(ok))
        raise bad_row(source, first_row + r, "armed", f"expected 1/0, got {values[r]!r}")
    nonzero: NDArray[np.bool_] = values != 0
    return nonzero


def log_from_columns(columns: dict[str, NDArray[Any]], source: str, first_row: int) -> CommandLog:
    """A chunk from its columns (name -> (n,) array); rows are counted from ``first_row``."""
    n = len(next(iter(columns.values()))) if columns else 0
    commands = np.zeros((n, 10), dtype=np.float32)
    for j, label in enumerate(INPUT_LABELS):
        if label in columns:
            commands[:, j] = _numbers(columns[label], label, source, first_row)
    override = _overrides(columns["override"], source, first_row) if "override" in columns else None
    armed = _armed(columns["armed"], source, first_row) if "armed" in columns else None
    battery = None
    if "battery" in columns:
        battery = _numbers(columns["battery"], "battery", source, first_row).astype(np.float32)
    return CommandLog(commands, override, armed, battery)


# -- CSV ------------------------------------------------------------------------------------------
