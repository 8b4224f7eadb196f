"""Command logs read in chunks: CSV (pyarrow or numpy), Parquet, Arrow IPC and ``.npy``.

Every reader yields :class:`~flightmix.logs.commands.CommandLog` chunks of bounded size, so a log
larger than memory is read in bounded memory. The columns are the same in every format
(:data:`~flightmix.logs.commands.REQUIRED_COLUMNS` and
:data:`~flightmix.logs.commands.OPTIONAL_COLUMNS`).

CSV is read in blocks of whole lines. Each block is parsed by pyarrow's CSV reader when pyarrow
is installed (the ``arrow`` extra), else by ``numpy.loadtxt``; both round numbers correctly to
float64, which are then rounded to float32, exactly as the per-cell reader of
:mod:`flightmix.logs.commands` does. A block that either rejects (a malformed row, an odd spelling)
is parsed again by that exact reader, which either accepts it (same values) or raises the
one-line error naming file, line and column.
"""

from __future__ import annotations

import io
import os
import sys
import warnings
from collections.abc import Callable, Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import CommandFileError, MixerError, located
from flightmix.firmware.mix_inputs import parse_override
from flightmix.firmware.tables import INPUT_LABELS
from flightmix.logs.commands import (
    _FALSE,
    _TRUE,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    CommandLog,
    header_columns,
    parse_commands,
)
from flightmix.params.schema import FLOAT32_MAX, short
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


def have_pyarrow() -> bool:
    """True when pyarrow (the ``arrow`` extra) can be imported."""
    try:
        import pyarrow  # noqa: F401
    except ImportError:
        return False
    return True


def _need_pyarrow(source: str, kind: str) -> Any:
    try:
        import pyarrow
    except ImportError:
        raise CommandFileError(
            f"{source}: {kind} files need pyarrow: pip install 'flightmix[arrow]'"
        ) from None
    return pyarrow


class CommandReader:
    """Chunks of a command log; iterate it, then close it (or use it in a ``with`` block).

    Attributes
    ----------
    source : str
        The file name (``<stdin>`` for ``-``).
    columns : list of str
        The log's columns.
    """

    source: str
    columns: list[str]

    def __iter__(self) -> Iterator[CommandLog]:  # pragma: no cover - abstract
        raise NotImplementedError

    def fraction_done(self) -> float | None:
        """How much of the log has been read (0..1), if known."""
        return None

    def close(self) -> None:
        """Release the file."""

    def __enter__(self) -> CommandReader:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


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


# -- column checks shared by every format ---------------------------------------------------------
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


def _bad_row(source: str, row: int, column: str, message: str) -> CommandFileError:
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
        raise _bad_row(source, first_row + r, column, f"expected {what}, got {x!r}")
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
        raise _bad_row(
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
                raise _bad_row(
                    source, first_row + r, "armed", f"expected 1/0 or true/false, got {short(t)}"
                )
            flags[i] = t in _TRUE
        return flags[inverse]
    if values.dtype.kind not in "iuf":
        raise CommandFileError(f"{source}: armed: expected booleans or 0/1, got {values.dtype}")
    ok = (values == 0) | (values == 1)
    if not ok.all():
        r = int(np.argmin(ok))
        raise _bad_row(source, first_row + r, "armed", f"expected 1/0, got {values[r]!r}")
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
            _need_pyarrow(source, "fast CSV")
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


# -- binary formats -------------------------------------------------------------------------------
class NpyReader(CommandReader):
    """A ``.npy`` log: a structured array with the named columns, or a plain (N, 6) or
    (N, 10) numeric array of commands. Read in chunks, without loading the whole file."""

    def __init__(self, f: BinaryIO, source: str, chunk_rows: int) -> None:
        self.source = source
        self._f = f
        self._chunk = max(1, chunk_rows)
        try:
            version = np.lib.format.read_magic(f)
            read = (
                np.lib.format.read_array_header_1_0
                if version == (1, 0)
                else np.lib.format.read_array_header_2_0
            )
            shape, fortran, dtype = read(f)
        except ValueError as exc:
            raise CommandFileError(f"{source}: not a .npy file: {exc}") from None
        if dtype.hasobject:
            raise CommandFileError(f"{source}: object arrays are not read (not safe)")
        if dtype.names is not None:
            if len(shape) != 1:
                raise CommandFileError(f"{source}: expected a 1-D structured array, got {shape}")
            self.columns = list(dtype.names)
            check_columns(self.columns, source)
            self._rows, self._row_items = shape[0], 1
        else:
            if len(shape) != 2 or shape[1] not in (6, 10) or fortran:
                raise CommandFileError(
                    f"{source}: expected an (N, 6) or (N, 10) array of commands or a structured "
                    f"array with named columns, got shape {shape}"
                )
            self.columns = list(INPUT_LABELS[: shape[1]])
            self._rows, self._row_items = shape[0], shape[1]
        self._dtype = dtype
        self._done = 0

    def fraction_done(self) -> float | None:
        return self._done / self._rows if self._rows else 1.0

    def close(self) -> None:
        self._f.close()

    def __iter__(self) -> Iterator[CommandLog]:
        row_bytes = self._dtype.itemsize * self._row_items
        while self._done < self._rows:
            n = min(self._chunk, self._rows - self._done)
            data = self._f.read(n * row_bytes)
            if len(data) != n * row_bytes:
                raise CommandFileError(
                    f"{self.source}: truncated: {self._rows} rows announced, "
                    f"{self._done + len(data) // row_bytes} present"
                )
            a = np.frombuffer(data, dtype=self._dtype)
            if self._dtype.names is not None:
                cols = {c: a[c] for c in self.columns}
            else:
                a = a.reshape(n, self._row_items)
                cols = {c: a[:, j] for j, c in enumerate(self.columns)}
            yield log_from_columns(cols, self.source, self._done + 1)
            self._done += n


def _arrow_columns_of(batch: Any, source: str, first_row: int) -> dict[str, NDArray[Any]]:
    import pyarrow as pa

    out: dict[str, NDArray[Any]] = {}
    for name, col in zip(batch.schema.names, batch.columns, strict=True):
        if col.null_count:
            r = int(np.argmax(col.is_null().to_numpy(zero_copy_only=False)))
            raise _bad_row(source, first_row + r, name, "missing value (null)")
        if pa.types.is_dictionary(col.type):
            col = col.cast(col.type.value_type)
        if pa.types.is_string(col.type) or pa.types.is_large_string(col.type):
            out[name] = np.array(col.to_pylist(), dtype=object)
        else:
            out[name] = col.to_numpy(zero_copy_only=False)
    return out


#: Rows of a Parquet row group read at once (pyarrow writes groups of 1,048,576 by default: at
#: most 80 MB of commands, as float64 with every column).
WHOLE_GROUP_ROWS = 1 << 20


class ParquetReader(CommandReader):
    """A Parquet log, read a row group (or a batch of a large one) at a time, in chunks of
    ``chunk_rows``."""

    def __init__(self, f: BinaryIO, source: str, chunk_rows: int) -> None:
        pa = _need_pyarrow(source, "Parquet")
        import pyarrow.parquet as pq

        self.source = source
        self._f = f
        try:
            self._file = pq.ParquetFile(f)
        except (pa.ArrowException, OSError) as exc:
            raise CommandFileError(f"{source}: not a Parquet file: {exc}") from None
        self.columns = list(self._file.schema_arrow.names)
        check_columns(self.columns, source)
        self._chunk = max(1, chunk_rows)
        self._rows = self._file.metadata.num_rows
        self._done = 0

    def fraction_done(self) -> float | None:
        return self._done / self._rows if self._rows else 1.0

    def close(self) -> None:
        self._file.close()
        self._f.close()

    def __iter__(self) -> Iterator[CommandLog]:
        import pyarrow as pa

        try:
            for batch in _rechunk(self._batches(), self._chunk):
                cols = _arrow_columns_of(batch, self.source, self._done + 1)
                yield log_from_columns(cols, self.source, self._done + 1)
                self._done += batch.num_rows
        except (pa.ArrowException, OSError) as exc:
            raise CommandFileError(f"{self.source}: cannot read: {exc}") from None

    def _batches(self) -> Iterator[Any]:
        """The file's record batches, one row group after the other (:func:`_rechunk` then
        cuts them into chunks).

        A row group of up to :data:`WHOLE_GROUP_ROWS` is read whole (in 60% of the time
        ``iter_batches`` takes); a larger one in batches, so that memory stays bounded. The
        file is never asked for all its groups at once: pyarrow then reads ahead and holds a
        growing share of the file (280 MB more for 10 M rows).
        """
        meta = self._file.metadata
        for group in range(self._file.num_row_groups):
            if meta.row_group(group).num_rows <= WHOLE_GROUP_ROWS:
                yield from self._file.read_row_group(group).to_batches()
            else:
                yield from self._file.iter_batches(batch_size=self._chunk, row_groups=[group])


def _rechunk(batches: Iterable[Any], rows: int) -> Iterator[Any]:
    """Record batches regrouped into batches of ``rows`` (the last one shorter).

    A file of small row groups or record batches (say 1,000 rows) still gives full chunks:
    10 M rows would otherwise make 10,000 chunks, each with its own overhead (and its own row
    group in a Parquet output). Rows wait here until they fill a chunk: memory holds at most one
    chunk and one batch.
    """
    import pyarrow as pa

    pending: list[Any] = []
    have = 0
    for batch in batches:
        if batch.num_rows == 0:
            continue
        if not pending and batch.num_rows == rows:
            yield batch  # as it is: no copy
            continue
        pending.append(batch)
        have += batch.num_rows
        if have >= rows:
            # One buffer per column (no copy when it already is), cut at the chunk size.
            table = pa.Table.from_batches(pending).combine_chunks()
            whole = have - have % rows
            yield from table.slice(0, whole).to_batches(max_chunksize=rows)
            rest = table.slice(whole)
            pending, have = rest.to_batches(), rest.num_rows
    if have:
        yield from pa.Table.from_batches(pending).combine_chunks().to_batches(max_chunksize=rows)


class ArrowReader(CommandReader):
    """An Arrow IPC log (the file format, or the stream format), a record batch at a time,
    regrouped into chunks of ``chunk_rows`` (a batch is the smallest piece the format reads)."""

    def __init__(self, f: BinaryIO, source: str, chunk_rows: int) -> None:
        pa = _need_pyarrow(source, "Arrow")
        self.source = source
        self._f = f
        self._chunk = max(1, chunk_rows)
        self._reader: Any
        try:
            self._reader = pa.ipc.open_file(f)
            self._batches = self._reader.num_record_batches
        except pa.ArrowInvalid:
            f.seek(0)
            try:
                self._reader = pa.ipc.open_stream(f)
            except pa.ArrowInvalid as exc:
                raise CommandFileError(f"{source}: not an Arrow IPC file: {exc}") from None
            self._batches = -1
        self.columns = list(self._reader.schema.names)
        check_columns(self.columns, source)
        self._done_batches = 0

    def fraction_done(self) -> float | None:
        if self._batches < 0:
            return None
        return self._done_batches / self._batches if self._batches else 1.0

    def close(self) -> None:
        self._f.close()

    def __iter__(self) -> Iterator[CommandLog]:
        import pyarrow as pa

        row = 1
        try:
            for batch in _rechunk(self._file_batches(), self._chunk):
                yield log_from_columns(_arrow_columns_of(batch, self.source, row), self.source, row)
                row += batch.num_rows
        except (pa.ArrowException, OSError) as exc:
            raise CommandFileError(f"{self.source}: cannot read: {exc}") from None

    def _file_batches(self) -> Iterator[Any]:
        batches: Iterable[Any]
        if self._batches >= 0:
            batches = (self._reader.get_batch(i) for i in range(self._batches))
        else:
            batches = self._reader
        for batch in batches:
            self._done_batches += 1
            yield batch
