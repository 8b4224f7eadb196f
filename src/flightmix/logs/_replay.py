"""Replay a command log through the mixer, chunk by chunk: read, mix into reused buffers, write.

Peak memory does not grow with the number of rows: one chunk of commands, one of outputs and
the formatting buffers are alive at a time. While one chunk is mixed and written the next is
read on another thread (pyarrow, numpy's parser, numba and file writes release the GIL).
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import threading
import time
from collections.abc import Callable, Generator, Iterator
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass
from functools import partial
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from flightmix import jit
from flightmix.firmware import OUTPUT_WARNING_LEVEL, AuxLike, Mixer
from flightmix.logs._commands import CommandLog
from flightmix.logs._readers import CHUNK_ROWS, CSV_BLOCK_BYTES, open_commands
from flightmix.logs._writers import OutputWriter, open_outputs
from flightmix.model import DEFAULT_AIR_DENSITY
from flightmix.params import N_OUTPUTS

ReplayProgress = Callable[[int, "float | None"], None]
"""Called after each chunk with (rows done, fraction of the input read or None if unknown)."""


@dataclass(frozen=True)
class ReplayResult:
    """What a replay did: ``rows`` mixed, and the warnings and errors of the whole log (as
    :meth:`Mixer.mix_batch` reports them for one batch); ``downward_rows``: rows with Fz > 0,
    ``small_fz_rows``: rows with 0 < |Fz| <= 1 (for the command line's slip warnings)."""

    rows: int
    warnings: tuple[str, ...]
    errors: tuple[str, ...]
    downward_rows: int = 0
    small_fz_rows: int = 0


def replay(
    mixer: Mixer,
    source: str | os.PathLike[str],
    dest: str | os.PathLike[str],
    *,
    override: int | str = 0,
    armed: bool = True,
    battery_voltage: float | None = None,
    rho: float = DEFAULT_AIR_DENSITY,
    aux: AuxLike | None = None,
    force: bool = False,
    progress: ReplayProgress | None = None,
    engine: str | None = None,
    chunk_rows: int = CHUNK_ROWS,
    block_bytes: int = CSV_BLOCK_BYTES,
    prefetch: bool = True,
    write_behind: bool = True,
) -> ReplayResult:
    """Mix every command of the log ``source`` and write the outputs to ``dest``.

    Formats follow the names (``.parquet``, ``.arrow``, ``.npy``, else CSV; ``-`` is CSV on
    standard input or output). Row n of the output equals ``mixer.mix(command n, ...)`` bit for
    bit, whatever the chunk size.

    Parameters
    ----------
    mixer
        The mixer.
    source, dest
        The command log and the output file (never overwritten unless ``force``; written
        atomically, so an error or Ctrl-C leaves no partial file).
    override, armed, battery_voltage
        For every row, unless the log has an ``override``, ``armed`` or ``battery`` column.
    rho, aux
        Air density (kg/m^3) and aux commands, for every row (see :meth:`Mixer.mix`).
    progress
        Called after each chunk (see :data:`ReplayProgress`).
    engine
        CSV parser: ``"pyarrow"`` or ``"numpy"`` (default pyarrow when installed).
    chunk_rows, block_bytes
        Chunk size: rows for binary formats, bytes of text for CSV.
    prefetch
        Read the next chunk on a second thread while this one is mixed and written.
    write_behind
        Write each chunk on a third thread while the next one is mixed (one write in flight;
        the outputs alternate between two sets of buffers). Chunks are then mixed on one
        thread, unless the output is CSV (whose formatter runs on every core); without it,
        on every core.

    Raises
    ------
    CommandFileError
        A malformed log: one line naming the file, the line (CSV) or row, and the column.
    OutputExistsError
        ``dest`` exists and ``force`` is false.
    """
    tally = _Tally()
    with (
        open_commands(source, engine=engine, chunk_rows=chunk_rows, block_bytes=block_bytes) as r,
        open_outputs(dest, force=force) as w,
    ):
        buffers = _OutputBuffers(columns=w.columnar)
        # Beside a writer thread of pyarrow's (Parquet, Arrow) or plain writes (npy), and the
        # reader, a chunk mixes faster on this thread alone: numba's workers spin while they
        # wait for a core those threads hold (10 M rows to Parquet, in process: 1.40-1.54 s
        # against 1.76-2.07). Beside the CSV formatter, itself on every core, a mix on one
        # thread held a core the formatter's workers waited for: there it runs on every core
        # too (10 M rows: 6.8-7.3 s against 7.5-8.0, 9.6 s of CPU against 12.4).
        parallel = None if w.parallel or not write_behind else False
        chunks = _prefetched(iter(r)) if prefetch else _plain(iter(r))
        with contextlib.closing(chunks), _WriteBehind(w, enabled=write_behind) as writes:
            for index, log in enumerate(chunks):
                n = log.commands.shape[0]
                out = buffers.get(n, slot=index % 2)
                batch = mixer.mix_batch(
                    log.commands,
                    override=log.override if log.override is not None else override,
                    armed=log.armed if log.armed is not None else armed,
                    battery_voltage=log.battery if log.battery is not None else battery_voltage,
                    rho=rho,
                    aux=aux,
                    out=out,
                    parallel=parallel,
                )
                writes.write(batch.raw, batch.pwm_us)
                tally = tally.after(mixer, log, batch.max_output, battery_voltage)
                if progress is not None:
                    progress(tally.rows, r.fraction_done())
            writes.wait()
    warnings, errors = mixer.batch_report(
        tally.rows, tally.over, tally.largest, tally.low, yaw_cut=tally.yaw_cut
    )
    return ReplayResult(tally.rows, warnings, errors, tally.downward, tally.small)


@dataclass(frozen=True)
class _Tally:
    """What a replay counts over its chunks for its report: rows mixed, rows ``over`` the
    output warning level (the ``largest`` output of them), rows mixed on a ``low`` battery,
    rows whose yaw the motor model's idle cut dropped, rows with Fz > 0 (``downward``) and with
    0 < |Fz| <= 1 (``small``)."""

    rows: int = 0
    over: int = 0
    largest: float = 1.0
    low: int = 0
    yaw_cut: int = 0
    downward: int = 0
    small: int = 0

    def after(
        self,
        mixer: Mixer,
        log: CommandLog,
        peak: NDArray[np.float32],
        battery_voltage: float | None,
    ) -> _Tally:
        """The tally with one more chunk: its commands ``log`` and their outputs' ``peak``."""
        n = log.commands.shape[0]
        high = int(np.count_nonzero(peak > OUTPUT_WARNING_LEVEL))
        fz = np.abs(log.commands[:, 2]) if n else np.zeros(0)
        return _Tally(
            rows=self.rows + n,
            over=self.over + high,
            largest=max(self.largest, float(peak.max())) if high else self.largest,
            low=self.low + _low_battery(mixer, log, battery_voltage, n),
            yaw_cut=self.yaw_cut + mixer.yaw_cut_rows(log.commands),
            downward=self.downward + (int(np.count_nonzero(log.commands[:, 2] > 0)) if n else 0),
            small=self.small + (int(np.count_nonzero((fz > 0) & (fz <= 1))) if n else 0),
        )


class _OutputBuffers:
    """Output arrays reused from chunk to chunk (fresh arrays of a million rows cost more in
    page faults than mixing them), in two slots: one is written while the other is mixed into.
    A columnar writer gets Fortran-ordered arrays, whose first n rows are not contiguous: one
    set is kept for each of the few chunk sizes a file has."""

    def __init__(self, *, columns: bool) -> None:
        self._order: Literal["C", "F"] = "F" if columns else "C"
        self._sets: dict[tuple[int, int], _Outputs] = {}

    def get(self, n: int, slot: int) -> _Outputs:
        if self._order == "C":
            have = self._sets.get((slot, 0))
            if have is None or have[0].shape[0] < n:
                have = self._sets[(slot, 0)] = self._new(n)
            return have[0][:n], have[1][:n], have[2][:n]
        if (slot, n) not in self._sets:
            if len(self._sets) >= 8:  # sizes keep changing: start again
                self._sets.clear()
            self._sets[(slot, n)] = self._new(n)
        return self._sets[(slot, n)]

    def _new(self, n: int) -> _Outputs:
        return (
            np.empty((n, N_OUTPUTS), dtype=np.float32, order=self._order),
            np.empty((n, N_OUTPUTS), dtype=np.int32, order=self._order),
            np.empty(n, dtype=np.float32),
        )


_Outputs = tuple[NDArray[np.float32], NDArray[np.int32], NDArray[np.float32]]


def _block_sigint() -> None:
    """In a helper thread: Ctrl-C goes to the main thread, which then stops at once (delivered
    to a helper, it would wait until that thread had finished its work)."""
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})


class _WriteBehind:
    """Hands each chunk's outputs to ``writer`` on a thread of its own, one write in flight:
    :meth:`write` first waits for the previous write (and raises its error). On leaving, the
    write in flight is finished before the output file is completed or thrown away."""

    def __init__(self, writer: OutputWriter, *, enabled: bool) -> None:
        self._writer = writer
        self._pool = (
            ThreadPoolExecutor(1, thread_name_prefix="flightmix-writer", initializer=_block_sigint)
            if enabled
            else None
        )
        self._pending: Future[None] | None = None

    def __enter__(self) -> _WriteBehind:
        return self

    def __exit__(self, *exc: object) -> None:
        # The write in flight finishes first. Its error, if any, is dropped here: either we are
        # leaving on an error already, or wait() has raised it.
        if self._pool is not None:
            self._pool.shutdown(wait=True)

    def write(self, raw: NDArray[np.float32], pwm_us: NDArray[np.int32]) -> None:
        if self._pool is None:
            self._writer.write(raw, pwm_us)
            return
        self.wait()
        self._pending = self._pool.submit(self._writer.write, raw, pwm_us)

    def wait(self) -> None:
        """Wait for the write in flight; raise its error."""
        pending, self._pending = self._pending, None
        if pending is not None:
            pending.result()


def _low_battery(mixer: Mixer, log: CommandLog, battery_voltage: float | None, n: int) -> int:
    """Rows of this chunk mixed with the battery below 1e-4 V (with the motor model)."""
    if not mixer.uses_motor_model or n == 0:
        return 0
    if log.battery is not None:
        return int(np.count_nonzero(log.battery < np.float32(1e-4)))
    volts = mixer._battery(battery_voltage)  # the default BATT_VOLT_MAX when None
    return n if np.float32(volts) < np.float32(1e-4) else 0


_DONE = object()


def _plain(chunks: Iterator[CommandLog]) -> Generator[CommandLog, None, None]:
    yield from chunks


def _prefetched(chunks: Iterator[CommandLog]) -> Generator[CommandLog, None, None]:
    """``chunks``, read one ahead on a daemon thread; its errors are raised here, in order."""
    q: queue.Queue[Any] = queue.Queue(maxsize=1)
    stop = threading.Event()

    def work() -> None:
        _block_sigint()
        try:
            for c in chunks:
                while not stop.is_set():
                    try:
                        q.put(c, timeout=0.1)
                        break
                    except queue.Full:  # try again unless stopped
                        continue
                if stop.is_set():
                    return
            q.put(_DONE)
        except BaseException as exc:  # handed to the consumer
            q.put(exc)

    t = threading.Thread(target=work, name="flightmix-reader", daemon=True)
    t.start()
    try:
        while True:
            item = q.get()
            if item is _DONE:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        deadline = time.monotonic() + 2.0
        # Let the reader see the stop flag and leave the file alone (a reader blocked on a
        # pipe is a daemon thread and is left behind).
        while t.is_alive() and time.monotonic() < deadline:
            with contextlib.suppress(queue.Empty):
                q.get(timeout=0.05)


def warm_up(include_readonly: bool = True) -> list[tuple[str, float]]:
    """Compile every kernel variant a replay or a batch is likely to need, or load it from
    numba's on-disk cache: single mix; batch serial (< 2048 rows) and parallel, for float32 and
    float64 commands (and read-only ones, e.g. memory-mapped); the CSV formatter.

    Returns (variant, seconds) for each; a cached variant loads in milliseconds.
    """
    from flightmix.logs._csvformat import RowFormatter

    mixer = Mixer({"PRIMARY_MIXER": 2})
    done: list[tuple[str, float]] = []

    def timed(name: str, fn: Callable[[], object]) -> None:
        t0 = time.perf_counter()
        fn()
        done.append((name, time.perf_counter() - t0))

    # numba first: the first single mixes of a process would otherwise run as Python and
    # leave the single-mix kernel uncompiled (flightmix.jit).
    timed("load numba", jit.load)
    timed("mix (one command)", lambda: mixer.mix([0.0, 0.0, -0.5, 0.0, 0.0, 0.0]))
    for dtype in (np.float32, np.float64):
        for readonly in (False, True) if include_readonly else (False,):
            for rows, kind in ((16, "serial"), (4096, "parallel")):
                cmds = np.zeros((rows, 6), dtype=dtype)
                cmds.flags.writeable = not readonly
                label = f"mix_batch {kind} {np.dtype(dtype).name}{' read-only' if readonly else ''}"
                timed(label, partial(mixer.mix_batch, cmds))
    batch = mixer.mix_batch(np.zeros((16, 6), dtype=np.float32))
    timed("CSV formatter", lambda: RowFormatter().format(batch.raw, batch.pwm_us))
    return done
