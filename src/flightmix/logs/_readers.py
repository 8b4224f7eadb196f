"""Command logs read in chunks: CSV (pyarrow or numpy), Parquet, Arrow IPC and ``.npy``.

Every reader yields :class:`~flightmix.logs._commands.CommandLog` chunks of bounded size, so a log
larger than memory is read in bounded memory. The columns are the same in every format
(:data:`~flightmix.logs._commands.REQUIRED_COLUMNS` and
:data:`~flightmix.logs._commands.OPTIONAL_COLUMNS`).

CSV is read in blocks of whole lines. Each block is parsed by pyarrow's CSV reader when pyarrow
is installed (the ``arrow`` extra), else by ``numpy.loadtxt``; both round numbers correctly to
float64, which are then rounded to float32, exactly as the per-cell reader of
:mod:`flightmix.logs._commands` does. A block that either rejects (a malformed row, an odd spelling)
is parsed again by that exact reader, which either accepts it (same values) or raises the
one-line error naming file, line and column.
"""

from __future__ import annotations

import io
import os
import sys
import warnings
from collections.abc import Callable, Iterator
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import CommandFileError, located
from flightmix.logs._binary_readers import ArrowReader, NpyReader, ParquetReader
from flightmix.logs._columns import log_from_columns
from flightmix.logs._commands import CommandLog, header_columns, parse_commands
from flightmix.logs._reader_base import CommandReader, have_pyarrow, need_pyarrow
from flightmix.textio import open_regular

#: Bytes of CSV text parsed at a time (whole lines; about 60,000 rows of commands).
CSV_BLOCK_BYTES = 4 << 20
#: The longest line of a CSV command log (a row of ten numbers and three flags is a few hundred
#: bytes): a file with no line break, such as /dev/zero's output, is refused, not read whole.
MAX_CSV_LINE_BYTES = 1 << 20
#: Rows per chunk for the binary formats (10 M rows to Parquet: 1.2 s in process, against 1.5
#: with chunks of 65,536).
CHUNK_ROWS = 1 << 18

FORMATS = ("csv", "parquet", "arrow", "npy")


def format_of(path: str) -> str:
    """The file format chosen by the name: ``.parquet``/``.pq``, ``.arrow``/``.feather``/
    ``.ipc``, ``.npy``; anything else (and ``-``, standard input/output) is CSV."""
    lower = path.lower()
    if lower.endswith((".parquet", ".pq")):
        return "parquet"
    if lower.endswith((".arrow", ".feather", ".ipc")):
        return "arrow"
    if lower.endswith(".npy"):
        return "npy"
    return "csv"


def open_commands(
    path: str | os.PathLike[str],
    *,
    engine: str | None = None,
    chunk_rows: int = CHUNK_ROWS,
    block_bytes: int = CSV_BLOCK_BYTES,
) -> CommandReader:
    """Open a command log for reading in chunks; the format follows the name (:func:`format_of`).

    Parameters
    ----------
    path
        The file, or ``-`` for CSV on standard input.
    engine
        For CSV: ``"pyarrow"`` or ``"numpy"``; default pyarrow when it is installed.
    chunk_rows
        Rows per chunk for Parquet, Arrow and npy files.
    block_bytes
        Bytes of CSV text per chunk (whole lines).
    """
    source = os.fspath(path)
    kind = format_of(source)
    if source == "-":
        return CsvReader(sys.stdin.buffer, "<stdin>", engine=engine, block_bytes=block_bytes)
    fd = open_regular(source, CommandFileError, hint=" (give - to read standard input)")
    f = os.fdopen(fd, "rb")  # closed by the reader
    try:
        if kind == "csv":
            return CsvReader(f, source, engine=engine, block_bytes=block_bytes)
        if kind == "npy":
            return NpyReader(f, source, chunk_rows)
        if kind == "parquet":
            return ParquetReader(f, source, chunk_rows)
        return ArrowReader(f, source, chunk_rows)
    except BaseException:
        f.close()
        raise


class CsvReader(CommandReader):
    """A CSV command log read in blocks of whole lines (see the module docstring)."""

    def __init__(
        self,
        stream: BinaryIO,
        source: str,
        *,
        engine: str | None,
        block_bytes: int,
        parse_header: Callable[[str, str, int], list[str]] = header_columns,
    ) -> None:
        self.source = source
        self._parse_header = parse_header  # (line, source, line number) -> column names
        self._stream = stream
        self._block_bytes = max(1024, block_bytes)
        if engine is None:
            engine = "pyarrow" if have_pyarrow() else "numpy"
        if engine not in ("pyarrow", "numpy"):
            raise CommandFileError(f"engine: expected pyarrow or numpy, got {engine!r}")
        if engine == "pyarrow":
            need_pyarrow(source, "fast CSV")
        self.engine = engine
        try:
            self._total: int | None = os.fstat(stream.fileno()).st_size
            if self._total == 0 and not os.path.isfile(source):
                self._total = None
        except (OSError, ValueError, io.UnsupportedOperation):
            self._total = None
        self._done = 0
        self._pending = b""
        self._eof = False
        self._line = 0  # lines consumed so far
        self._header_line, self.columns = self._read_header()
        self._width = len(self.columns)

    def close(self) -> None:
        if self._stream is not sys.stdin.buffer:
            self._stream.close()

    def fraction_done(self) -> float | None:
        if not self._total:
            return None
        return min(1.0, self._done / self._total)

    def _fill(self) -> bool:
        """Read more bytes into the pending buffer; False at the end of the file."""
        if self._eof:
            return False
        try:
            more = self._stream.read(self._block_bytes)
        except OSError as exc:
            raise CommandFileError(f"{self.source}: cannot read: {exc.strerror or exc}") from None
        if not more:
            self._eof = True
            return False
        self._done += len(more)
        self._pending += more
        return True

    def _read_header(self) -> tuple[str, list[str]]:
        first = True
        while True:
            cut = self._pending.find(b"\n")
            while cut < 0 and self._fill():
                cut = self._pending.find(b"\n")
                if cut < 0:
                    self._line_not_too_long(len(self._pending), self._line + 1)
            if cut < 0:
                line_bytes, self._pending = self._pending, b""
            else:
                line_bytes, self._pending = self._pending[: cut + 1], self._pending[cut + 1 :]
            if first and line_bytes.startswith(b"\xef\xbb\xbf"):
                line_bytes = line_bytes[3:]
            first = False
            self._line += 1
            try:
                line = line_bytes.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise CommandFileError(
                    located(
                        self.source, self._line, f"cannot read: not UTF-8 text (byte {exc.start})"
                    )
                ) from None
            if line.strip():
                return line.rstrip("\r\n"), self._parse_header(line, self.source, self._line)
            if cut < 0:
                raise CommandFileError(
                    f"{self.source}: empty file: expected a header line naming the columns"
                )

    def _line_not_too_long(self, size: int, line: int) -> None:
        if size > MAX_CSV_LINE_BYTES:
            raise CommandFileError(
                located(
                    self.source,
                    line,
                    f"a line longer than {MAX_CSV_LINE_BYTES // 1024} kB: not a command log "
                    "(one command per line)",
                )
            )

    def _blocks(self) -> Iterator[tuple[int, bytes]]:
        """(number of the block's first line, block of whole lines)."""
        while True:
            while len(self._pending) < self._block_bytes and self._fill():
                pass
            if not self._pending:
                return
            cut = self._pending.rfind(b"\n")
            while cut < 0 and self._fill():  # a line longer than a block
                cut = self._pending.rfind(b"\n")
                if cut < 0:
                    self._line_not_too_long(len(self._pending), self._line + 1)
            if cut < 0 or self._eof:
                block, self._pending = self._pending, b""
            else:
                block, self._pending = self._pending[: cut + 1], self._pending[cut + 1 :]
            first = self._line + 1
            self._line += block.count(b"\n") + (0 if block.endswith(b"\n") else 1)
            yield first, block

    def __iter__(self) -> Iterator[CommandLog]:
        for first_line, block in self._blocks():
            log = None
            try:
                log = self._fast(block)
            except (CommandFileError, ValueError, UnicodeDecodeError):
                log = None
            if log is None:
                log = self._exact(first_line, block)
            if log.commands.shape[0]:
                yield log

    def _exact(self, first_line: int, block: bytes) -> CommandLog:
        """The per-cell reader on one block: the exact error message, or the same values."""
        try:
            text = block.decode("utf-8")
        except UnicodeDecodeError as exc:
            line = first_line + block[: exc.start].count(b"\n")
            column = exc.start - (block.rfind(b"\n", 0, exc.start) + 1)
            raise CommandFileError(
                located(
                    self.source, line, f"cannot read: not UTF-8 text (byte {column} of the line)"
                )
            ) from None
        return parse_commands(
            [self._header_line, *text.splitlines()], self.source, line_offset=first_line - 2
        )

    def _fast(self, block: bytes) -> CommandLog | None:
        if self.engine == "pyarrow":
            columns = self._arrow_columns(block)
        else:
            columns = self._numpy_columns(block)
        if columns is None:
            return None
        return log_from_columns(columns, self.source, 0)

    def _arrow_columns(self, block: bytes) -> dict[str, NDArray[Any]] | None:
        import pyarrow as pa
        import pyarrow.compute as pc
        import pyarrow.csv as pacsv

        text_cols = {"override", "armed"}
        types = {c: (pa.string() if c in text_cols else pa.float64()) for c in self.columns}
        try:
            table = pacsv.read_csv(
                pa.py_buffer(block),
                read_options=pacsv.ReadOptions(column_names=self.columns, use_threads=True),
                parse_options=pacsv.ParseOptions(
                    quote_char=False, double_quote=False, ignore_empty_lines=True
                ),
                convert_options=pacsv.ConvertOptions(
                    column_types=types,
                    null_values=[],
                    strings_can_be_null=False,
                    quoted_strings_can_be_null=False,
                ),
            )
        except (pa.ArrowInvalid, pa.ArrowNotImplementedError):
            return None
        out: dict[str, NDArray[Any]] = {}
        for c in self.columns:
            col = table.column(c)
            if c in text_cols:
                codes = pc.dictionary_encode(col).combine_chunks()
                values = np.array(codes.dictionary.to_pylist(), dtype=object)
                out[c] = values[codes.indices.to_numpy(zero_copy_only=False)]
            else:
                out[c] = col.to_numpy()
        return out

    def _numpy_columns(self, block: bytes) -> dict[str, NDArray[Any]] | None:
        raw = np.frombuffer(block, dtype=np.uint8)
        ends = np.flatnonzero(raw == 10)
        if not block.endswith(b"\n"):
            ends = np.append(ends, raw.shape[0])
        commas = np.cumsum(raw == 44)
        per_line = np.diff(np.concatenate(([0], commas[np.minimum(ends, raw.shape[0] - 1)])))
        starts = np.concatenate(([0], ends[:-1] + 1))
        length = ends - starts
        blank = (length == 0) | ((length == 1) & (raw[np.minimum(starts, raw.shape[0] - 1)] == 13))
        if not ((per_line == self._width - 1) | blank).all():
            return None  # a blank line or a row of the wrong width: the exact reader decides
        text = block.decode("utf-8")
        numeric = [k for k, c in enumerate(self.columns) if c not in ("override", "armed")]
        with warnings.catch_warnings():  # blank lines are skipped, as they should be
            warnings.simplefilter("ignore", UserWarning)
            return self._loadtxt(text, numeric)

    def _loadtxt(self, text: str, numeric: list[int]) -> dict[str, NDArray[Any]]:
        values = np.loadtxt(
            io.StringIO(text), delimiter=",", dtype=np.float64, comments=None,
            usecols=numeric, ndmin=2, quotechar=None,
        )  # fmt: skip
        out = {self.columns[k]: values[:, i] for i, k in enumerate(numeric)}
        for k, c in enumerate(self.columns):
            if c in ("override", "armed"):
                out[c] = np.loadtxt(
                    io.StringIO(text), delimiter=",", dtype=str, comments=None,
                    usecols=[k], ndmin=1, quotechar=None,
                )  # fmt: skip
        return out
