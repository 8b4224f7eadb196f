"""The binary command logs, read in chunks of bounded size: ``.npy`` (:class:`NpyReader`),
Parquet (:class:`ParquetReader`) and Arrow IPC (:class:`ArrowReader`); open one with
:func:`flightmix.logs._readers.open_commands`.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from typing import Any, BinaryIO

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import CommandFileError
from flightmix.firmware import INPUT_LABELS
from flightmix.logs._columns import bad_row, check_columns, log_from_columns
from flightmix.logs._commands import CommandLog
from flightmix.logs._reader_base import CommandReader, need_pyarrow

__all__ = [
    "WHOLE_GROUP_ROWS",
    "ArrowReader",
    "NpyReader",
    "ParquetReader",
    "arrow_columns_of",
    "rechunk",
]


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


def arrow_columns_of(batch: Any, source: str, first_row: int) -> dict[str, NDArray[Any]]:
    import pyarrow as pa

    out: dict[str, NDArray[Any]] = {}
    for name, col in zip(batch.schema.names, batch.columns, strict=True):
        if col.null_count:
            r = int(np.argmax(col.is_null().to_numpy(zero_copy_only=False)))
            raise bad_row(source, first_row + r, name, "missing value (null)")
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
        pa = need_pyarrow(source, "Parquet")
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
            for batch in rechunk(self._batches(), self._chunk):
                cols = arrow_columns_of(batch, self.source, self._done + 1)
                yield log_from_columns(cols, self.source, self._done + 1)
                self._done += batch.num_rows
        except (pa.ArrowException, OSError) as exc:
            raise CommandFileError(f"{self.source}: cannot read: {exc}") from None

    def _batches(self) -> Iterator[Any]:
        """The file's record batches, one row group after the other (:func:`rechunk` then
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


def rechunk(batches: Iterable[Any], rows: int) -> Iterator[Any]:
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
        pa = need_pyarrow(source, "Arrow")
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
            for batch in rechunk(self._file_batches(), self._chunk):
                yield log_from_columns(arrow_columns_of(batch, self.source, row), self.source, row)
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
