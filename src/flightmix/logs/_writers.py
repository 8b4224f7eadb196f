"""Batch outputs written in chunks: CSV, Parquet, Arrow IPC and ``.npy``, atomically.

Columns in every format: ``raw_0..raw_13`` (float32) and ``pwm_us_0..pwm_us_13`` (int32), one
row per command. CSV prints raw values with ``%.9g`` and pulse widths with ``%d``, byte for
byte as flightmix always has (:mod:`flightmix.logs._csvformat`). A file is written to a
temporary file next to it and moved into place only when complete (:mod:`flightmix.atomic`):
an error or Ctrl-C leaves no partial output. ``-`` writes CSV to standard output, as it goes.
"""

from __future__ import annotations

import contextlib
import os
import sys
from collections.abc import Iterator
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from flightmix.atomic import atomic_binary_output
from flightmix.errors import CommandFileError
from flightmix.logs._commands import OUTPUT_COLUMNS
from flightmix.logs._csvformat import RowFormatter
from flightmix.logs._readers import format_of
from flightmix.params import N_OUTPUTS

#: The numpy dtype of one output row in a ``.npy`` file (a structured array).
NPY_DTYPE = np.dtype(
    [(f"raw_{i}", "<f4") for i in range(N_OUTPUTS)]
    + [(f"pwm_us_{i}", "<i4") for i in range(N_OUTPUTS)]
)


class OutputWriter:
    """Writes chunks of outputs; see :func:`open_outputs`."""

    rows: int = 0
    #: Whether the writer takes one output column at a time: it is then handed Fortran-ordered
    #: arrays, whose columns it stores without a copy.
    columnar: bool = False
    #: Whether the writer itself works on every core (numba's workers: the CSV formatter).
    parallel: bool = False

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        """Append rows: ``raw`` (n, 14) float32 and ``pwm_us`` (n, 14) int32."""
        raise NotImplementedError  # pragma: no cover

    def finish(self) -> None:
        """Complete the file (footer, header)."""


#: Rows the CSV writer formats at a time (a multiple of the formatter's block of 4,096 rows).
SLICE_ROWS = 16384


class CsvWriter(OutputWriter):
    parallel = True

    def __init__(self, f: BinaryIO) -> None:
        self._f = f
        self._fmt = RowFormatter()
        f.write((",".join(OUTPUT_COLUMNS) + "\n").encode("ascii"))

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        # Formatted SLICE_ROWS rows at a time: the text buffer (up to 448 bytes a row) stays
        # at a few MB whatever the chunk size.
        n = raw.shape[0]
        for start in range(0, n, SLICE_ROWS):
            stop = min(n, start + SLICE_ROWS)
            for piece in self._fmt.format(raw[start:stop], pwm_us[start:stop]):
                self._f.write(piece)
        self.rows += n

    def finish(self) -> None:
        self._f.flush()


def _arrow_schema() -> Any:
    import pyarrow as pa

    return pa.schema(
        [pa.field(f"raw_{i}", pa.float32(), nullable=False) for i in range(N_OUTPUTS)]
        + [pa.field(f"pwm_us_{i}", pa.int32(), nullable=False) for i in range(N_OUTPUTS)]
    )


def _record_batch(raw: NDArray[np.float32], pwm_us: NDArray[np.int32], schema: Any) -> Any:
    import pyarrow as pa

    # A column of a Fortran-ordered array is contiguous: no copy, here or in pyarrow.
    arrays = [pa.array(np.ascontiguousarray(raw[:, i])) for i in range(N_OUTPUTS)]
    arrays += [pa.array(np.ascontiguousarray(pwm_us[:, i])) for i in range(N_OUTPUTS)]
    return pa.record_batch(arrays, schema=schema)


def parquet_compression(raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> dict[str, str]:
    """The codec of each Parquet output column, chosen from the first chunk: ``"snappy"`` for a
    column that is constant there (an unused output: snappy shrinks it about twenty-fold at
    memory speed), ``"none"`` for the others (mixed floats barely compress, and compressing
    them took twice as long as everything else the writer does).

    >>> raw = np.zeros((3, 14), np.float32); raw[:, 0] = [0.1, 0.2, 0.3]
    >>> codecs = parquet_compression(raw, np.full((3, 14), 1000, np.int32))
    >>> codecs["raw_0"], codecs["raw_1"], codecs["pwm_us_0"]
    ('none', 'snappy', 'snappy')
    """
    codecs: dict[str, str] = {}
    for prefix, values in (("raw", raw), ("pwm_us", pwm_us)):
        constant = np.all(values == values[:1], axis=0) if values.shape[0] else np.ones(N_OUTPUTS)
        for i in range(N_OUTPUTS):
            codecs[f"{prefix}_{i}"] = "snappy" if constant[i] else "none"
    return codecs


class ParquetWriter(OutputWriter):
    columnar = True

    def __init__(self, f: BinaryIO) -> None:
        self._f = f
        self._schema = _arrow_schema()
        self._w: Any = None  # opened at the first chunk, which chooses the codecs

    def _open(self, codecs: dict[str, str]) -> None:
        import pyarrow.parquet as pq

        # No dictionary pages: outputs are floats that rarely repeat, and building the
        # dictionaries (then dropping them) took two thirds of the writing time. No column
        # statistics (min/max per row group) either: a fifth of what was left, for files that
        # are read whole.
        self._w = pq.ParquetWriter(
            self._f, self._schema, use_dictionary=False, write_statistics=False,
            compression=codecs,
        )  # fmt: skip

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        if self._w is None:
            self._open(parquet_compression(raw, pwm_us))
        self._w.write_batch(_record_batch(raw, pwm_us, self._schema))
        self.rows += raw.shape[0]

    def finish(self) -> None:
        if self._w is None:  # no rows: a valid file with the schema and nothing else
            self._open({name: "snappy" for name in self._schema.names})
        self._w.close()


class ArrowWriter(OutputWriter):
    columnar = True

    def __init__(self, f: BinaryIO) -> None:
        import pyarrow as pa

        self._schema = _arrow_schema()
        self._w = pa.ipc.new_file(f, self._schema)

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        self._w.write_batch(_record_batch(raw, pwm_us, self._schema))
        self.rows += raw.shape[0]

    def finish(self) -> None:
        self._w.close()


class NpyWriter(OutputWriter):
    """A structured ``.npy`` array (:data:`NPY_DTYPE`); the header, which holds the number of
    rows, is written with room to spare and rewritten at the end."""

    _HEADER_BYTES = 64 * 16

    def __init__(self, f: BinaryIO) -> None:
        self._f = f
        self._words = np.empty((SLICE_ROWS, 2 * N_OUTPUTS), dtype="<u4")
        f.write(self._header(0))

    def _header(self, rows: int) -> bytes:
        text = repr({"descr": np.lib.format.dtype_to_descr(NPY_DTYPE), "fortran_order": False,
                     "shape": (rows,)})  # fmt: skip
        body = text.encode("latin1")
        pad = self._HEADER_BYTES - 10 - len(body) - 1
        return (
            b"\x93NUMPY\x01\x00"
            + (len(body) + pad + 1).to_bytes(2, "little")
            + body
            + (b" " * pad + b"\n")
        )

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        # A row of NPY_DTYPE is 14 float32 then 14 int32, packed: as 28 4-byte words, each
        # slice is two plain 2-D copies into a small buffer that stays in the cache, then one
        # write. (One structured field at a time, chunks of 262,144 rows took 3 s per 10 M.)
        n = raw.shape[0]
        for start in range(0, n, SLICE_ROWS):
            stop = min(n, start + SLICE_ROWS)
            words = self._words[: stop - start]
            words[:, :N_OUTPUTS] = raw[start:stop].view(np.uint32)
            words[:, N_OUTPUTS:] = pwm_us[start:stop].view(np.uint32)
            self._f.write(words.data)
        self.rows += n

    def finish(self) -> None:
        self._f.seek(0)
        self._f.write(self._header(self.rows))
        self._f.seek(0, os.SEEK_END)


@contextlib.contextmanager
def open_outputs(path: str | os.PathLike[str], *, force: bool = False) -> Iterator[OutputWriter]:
    """A writer for batch outputs; the format follows the name (as for inputs: ``.parquet``,
    ``.arrow``, ``.npy``, else CSV; ``-`` is CSV on standard output).

    The file appears, complete, when the block ends without an error; it is never overwritten
    unless ``force``.
    """
    target = os.fspath(path)
    kind = format_of(target)
    if target == "-":
        w = CsvWriter(sys.stdout.buffer)
        yield w
        w.finish()
        return
    if kind in ("parquet", "arrow"):
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            raise CommandFileError(
                f"{target}: {kind} files need pyarrow: pip install 'flightmix[arrow]'"
            ) from None
    with atomic_binary_output(target, force=force) as f:
        writer: OutputWriter
        if kind == "csv":
            writer = CsvWriter(f)
        elif kind == "parquet":
            writer = ParquetWriter(f)
        elif kind == "arrow":
            writer = ArrowWriter(f)
        else:
            writer = NpyWriter(f)
        try:
            yield writer
        except BaseException:
            with contextlib.suppress(Exception):  # the temporary file goes anyway
                writer.finish()
            raise
        writer.finish()
