"""Batch command files (CSV) in, batch output files (CSV) out: the I/O around ``mix_batch``.

Input: a header naming the columns ``Fx,Fy,Fz,Qx,Qy,Qz`` (required), and optionally
``u6,u7,u8,u9``, ``override`` (firmware bitfield 0..1023 or none/attitude/throttle/both),
``armed`` (1/0, true/false) and ``battery`` (volts), in any order; one command per row.
Output: columns ``raw_0..raw_13,pwm_us_0..pwm_us_13``, one row per input row.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import CommandFileError, MixerError, expect_type, located
from flightmix.firmware import BatchOutput, parse_override
from flightmix.model import INPUT_LABELS
from flightmix.params import FLOAT32_MAX, N_OUTPUTS, short

REQUIRED_COLUMNS: tuple[str, ...] = INPUT_LABELS[:6]
OPTIONAL_COLUMNS: tuple[str, ...] = (*INPUT_LABELS[6:], "override", "armed", "battery")
OUTPUT_COLUMNS: tuple[str, ...] = tuple(
    [f"raw_{i}" for i in range(N_OUTPUTS)] + [f"pwm_us_{i}" for i in range(N_OUTPUTS)]
)
_TRUE = {"1", "true", "yes", "armed"}
_FALSE = {"0", "false", "no", "disarmed"}

Progress = Callable[[int, int], None]
"""Called with (rows done, rows in all) while a long file is read or written."""


@dataclass(frozen=True, eq=False)
class CommandLog:
    """Commands read from a file: ``commands`` (N, 10) float32 and the optional per-row
    ``override`` (N,) int32, ``armed`` (N,) bool and ``battery`` (N,) float32 (volts)."""

    commands: NDArray[np.float32]
    override: NDArray[np.int32] | None
    armed: NDArray[np.bool_] | None
    battery: NDArray[np.float32] | None


def read_commands(path: str | os.PathLike[str], progress: Progress | None = None) -> CommandLog:
    """Read a whole batch command CSV file into memory.

    The file is read in blocks (:func:`flightmix.logs._readers.open_commands`, any size), but the
    result holds every row: about 40 bytes per row (more with ``override``, ``armed``,
    ``battery``), plus the blocks while they are joined. For a log of any length in bounded
    memory, iterate :func:`~flightmix.logs._readers.open_commands` (as ``flightmix mix --input``
    does) instead.

    Parameters
    ----------
    path
        A regular file (a FIFO or a device is refused), or ``-`` for standard input.
    progress
        Called as ``progress(done, 1000)`` with the thousandths of the file read so far.

    Returns
    -------
    CommandLog
        Every row of the file.

    Raises
    ------
    CommandFileError
        Naming the file, line and column of the first problem.
    """
    from flightmix.logs._readers import open_commands

    expect_type(path, (str, os.PathLike), "path", "a file name (str or os.PathLike)")
    with open_commands(path) as reader:
        parts = []
        for log in reader:
            parts.append(log)
            if progress is not None:
                progress(int(1000 * (reader.fraction_done() or 0.0)), 1000)
        columns = reader.columns
    return _concatenate(parts, columns)


def _concatenate(parts: list[CommandLog], columns: list[str]) -> CommandLog:
    """One log of the chunks ``parts`` of a log with these ``columns``."""

    def joined(field: str, present: bool, dtype: type[np.generic]) -> NDArray[Any] | None:
        if not present:
            return None
        arrays = [getattr(p, field) for p in parts]
        return np.concatenate(arrays) if arrays else np.zeros(0, dtype=dtype)

    commands = (
        np.concatenate([p.commands for p in parts])
        if parts
        else np.zeros((0, 10), dtype=np.float32)
    )
    return CommandLog(
        np.ascontiguousarray(commands, dtype=np.float32),
        joined("override", "override" in columns, np.int32),
        joined("armed", "armed" in columns, np.bool_),
        joined("battery", "battery" in columns, np.float32),
    )


def parse_commands(
    lines: list[str], source: str, progress: Progress | None = None, *, line_offset: int = 0
) -> CommandLog:
    """Parse the lines of a batch command CSV file (see :func:`read_commands`).

    ``line_offset`` is added to the line numbers of the rows in messages (for a block of a
    longer file, given with the file's header line in front).
    """
    header_at = next((i for i, line in enumerate(lines) if line.strip()), None)
    if header_at is None:
        raise CommandFileError(f"{source}: empty file: expected a header line naming the columns")
    columns = header_columns(lines[header_at], source, header_at + 1)
    body = [
        (i + 1 + line_offset, line)
        for i, line in enumerate(lines[header_at + 1 :], start=header_at + 1)
        if line.strip()
    ]
    n = len(body)
    width = len(columns)
    input_cols = [(k, INPUT_LABELS.index(c)) for k, c in enumerate(columns) if c in INPUT_LABELS]
    commands = np.zeros((n, 10), dtype=np.float32)
    override = np.zeros(n, dtype=np.int32) if "override" in columns else None
    armed = np.zeros(n, dtype=np.bool_) if "armed" in columns else None
    battery = np.zeros(n, dtype=np.float32) if "battery" in columns else None
    k_ovr = columns.index("override") if override is not None else -1
    k_arm = columns.index("armed") if armed is not None else -1
    k_bat = columns.index("battery") if battery is not None else -1
    chunk = 65536
    for start in range(0, n, chunk):
        part = body[start : start + chunk]
        fields = [line.split(",") for _, line in part]
        for (lineno, _), row in zip(part, fields, strict=True):
            if len(row) != width:
                raise CommandFileError(
                    located(
                        source,
                        lineno,
                        f"expected {width} values ({','.join(columns)}), got {len(row)}",
                    )
                )
        block = _numbers(fields, [k for k, _ in input_cols] + ([k_bat] if k_bat >= 0 else []))
        if block is None:  # something did not parse: find and name it
            _raise_first_bad(part, fields, columns, input_cols, k_bat, source)
            raise AssertionError("unreachable")  # pragma: no cover
        commands[start : start + len(part), [j for _, j in input_cols]] = block[
            :, : len(input_cols)
        ]
        if battery is not None:
            battery[start : start + len(part)] = block[:, -1]
        for r, ((lineno, _), row) in enumerate(zip(part, fields, strict=True)):
            if override is not None:
                try:
                    override[start + r] = parse_override(row[k_ovr].strip())
                except MixerError as exc:
                    raise CommandFileError(located(source, lineno, str(exc))) from None
            if armed is not None:
                flag = row[k_arm].strip().lower()
                if flag not in _TRUE and flag not in _FALSE:
                    raise CommandFileError(
                        located(source, lineno, f"armed: expected 1/0 or true/false, got {flag!r}")
                    )
                armed[start + r] = flag in _TRUE
        if progress is not None:
            progress(min(n, start + chunk), n)
    return CommandLog(commands, override, armed, battery)


def header_columns(line: str, source: str, lineno: int) -> list[str]:
    """The column names of a header line, checked: known names, no duplicates, Fx..Qz there."""
    columns = [c.strip() for c in line.split(",")]
    known = set(REQUIRED_COLUMNS) | set(OPTIONAL_COLUMNS)
    for c in columns:
        if c not in known:
            raise CommandFileError(
                located(
                    source,
                    lineno,
                    f"unknown column {c!r}: expected "
                    f"{','.join(REQUIRED_COLUMNS)} and optionally {','.join(OPTIONAL_COLUMNS)}",
                )
            )
        if columns.count(c) > 1:
            raise CommandFileError(located(source, lineno, f"column {c!r} appears twice"))
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise CommandFileError(located(source, lineno, f"missing column(s) {', '.join(missing)}"))
    return columns


def _numbers(fields: list[list[str]], cols: list[int]) -> NDArray[np.float64] | None:
    """The numeric columns of a block as float64, or None if any value is not a finite number."""
    try:
        block = np.array([[float(row[k]) for k in cols] for row in fields], dtype=np.float64)
    except (ValueError, OverflowError):
        return None
    if block.size and not (np.abs(block) <= FLOAT32_MAX).all():
        return None
    if any("_" in row[k] for row in fields for k in cols):
        return None
    return block.reshape(len(fields), len(cols))


def _raise_first_bad(
    part: list[tuple[int, str]],
    fields: list[list[str]],
    columns: list[str],
    input_cols: list[tuple[int, int]],
    k_bat: int,
    source: str,
) -> None:
    cols = [k for k, _ in input_cols] + ([k_bat] if k_bat >= 0 else [])
    for (lineno, _), row in zip(part, fields, strict=True):
        for k in cols:
            text = row[k].strip()
            try:
                if "_" in text:
                    raise ValueError(text)  # caught below
                x = float(text)
            except ValueError:
                raise CommandFileError(
                    located(source, lineno, f"{columns[k]}: expected a number, got {short(text)}")
                ) from None
            if not math.isfinite(x):
                raise CommandFileError(
                    located(source, lineno, f"{columns[k]}: expected a finite number, got {text!r}")
                )
            if not abs(x) <= FLOAT32_MAX:
                raise CommandFileError(
                    located(source, lineno, f"{columns[k]}: {text} does not fit in float32")
                )


def write_outputs(
    path: str | os.PathLike[str],
    batch: BatchOutput,
    *,
    force: bool = False,
    progress: Progress | None = None,
) -> None:
    """Write ``batch`` as CSV (``raw_0..raw_13,pwm_us_0..pwm_us_13``), atomically.

    Raw values are float32 printed with 9 significant digits (they read back exactly). The
    format follows the name as in :func:`flightmix.logs._writers.open_outputs` (``.parquet``,
    ``.arrow``, ``.npy``, else CSV).
    """
    from flightmix.logs._writers import open_outputs

    n = batch.raw.shape[0]
    chunk = 65536
    with open_outputs(path, force=force) as w:
        for start in range(0, n, chunk):
            w.write(batch.raw[start : start + chunk], batch.pwm_us[start : start + chunk])
            if progress is not None:
                progress(min(n, start + chunk), n)
