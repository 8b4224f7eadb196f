"""``flightmix sim --airframe AF --outputs-log LOG``: replay the board's outputs open loop.

::

    flightmix sim --airframe AIRFRAME --outputs-log LOG [--start-altitude H] [-o TRACE.csv]
                  [--json] [--force]

No parameter file: no controller and no mixer. The log's rows (``t_s`` and, for each board
output K the airframe drives, ``pwm_us_K`` or ``raw_K``; CSV, Parquet or Arrow, read in
chunks as ``flightmix mix --input`` reads its logs) are held from their time to the next row's
and integrated by the simulator's physics (:mod:`flightmix.sim._openloop`, RK4 steps of at most
1 ms landing on every log time). Prints what the vehicle did; ``-o`` writes ``sim``'s trace,
one row per log row. Exit codes: 0 replayed (an open-loop replay has no verdict), 2 bad input
(one line naming the file, the row and the column).
"""

from __future__ import annotations

import argparse
import functools
import math
import re
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, BinaryIO

from flightmix.errors import EXIT_OK, CommandFileError, SimError, located

if TYPE_CHECKING:  # numpy is imported where the work is: ``flightmix --help`` stays light
    import numpy as np
    from numpy.typing import NDArray

    #: Parses a CSV block again line by line: its columns and each row's line number.
    Relocate = Callable[[], tuple[dict[str, NDArray[Any]], NDArray[np.int64]]]

#: ``pwm_us_K`` or ``raw_K``.
_OUTPUT_COLUMN = re.compile(r"^(pwm_us|raw)_([0-9]+)$")
N_OUTPUTS = 14
PWM_MIN_US = 1000
PWM_MAX_US = 2000


def add_arguments(p: argparse.ArgumentParser) -> None:
    """The open-loop options of ``flightmix sim``."""
    p.add_argument(
        "--outputs-log",
        metavar="LOG",
        help="replay the board's outputs open loop (no PARAMS: no controller, no mixer): a "
        "CSV, Parquet or Arrow log with t_s and pwm_us_K or raw_K per output K",
    )
    p.add_argument(
        "--start-altitude",
        type=float,
        metavar="H",
        help="with --outputs-log: start at rest, level, H m up (default 0: on the ground)",
    )


# -- the log's columns -----------------------------------------------------------------------------
@dataclass(frozen=True)
class OutputColumns:
    """Which column commands each board output.

    Attributes
    ----------
    driven
        ``output -> column`` for the outputs the airframe drives (``pwm_us_K`` when the log
        has it: the pulse the board sent; else ``raw_K``).
    idle
        ``column -> output`` for the outputs the airframe does not drive: they must stay at
        1000 us (raw 0), as the board leaves an unused output.
    labels
        ``output -> "rotor0 (out 0)"`` for the reports.
    """

    driven: dict[int, str]
    idle: dict[str, int]
    labels: dict[int, str]


def output_columns(columns: list[str], labels: dict[int, str], source: str) -> OutputColumns:
    """Check the log's ``columns`` against the airframe's outputs ``labels`` (output ->
    name) and choose the column of each output.

    Raises
    ------
    CommandFileError
        A column that is neither ``t_s`` nor an output, an output index beyond the board's 14,
        a duplicate, or an output of the airframe without a column (one line each).
    """
    seen: set[str] = set()
    have: dict[int, dict[str, str]] = {}
    for c in columns:
        if c in seen:
            raise CommandFileError(f"{source}: column {c!r} appears twice")
        seen.add(c)
        if c == "t_s":
            continue
        m = _OUTPUT_COLUMN.match(c)
        if m is None:
            raise CommandFileError(
                f"{source}: unknown column {c!r}: expected t_s and pwm_us_K or raw_K per board "
                "output K (0..13)"
            )
        k = int(m.group(2))
        if k >= N_OUTPUTS:
            raise CommandFileError(
                f"{source}: column {c!r}: unknown output index {k}: the board has outputs 0..13"
            )
        have.setdefault(k, {})[m.group(1)] = c
    if "t_s" not in seen:
        raise CommandFileError(f"{source}: missing column t_s (the time of each row, s)")
    driven: dict[int, str] = {}
    for k, label in sorted(labels.items()):
        kinds = have.get(k, {})
        if not kinds:
            raise CommandFileError(
                f"{source}: missing column pwm_us_{k} (or raw_{k}): the command of {label}"
            )
        driven[k] = kinds.get("pwm_us", kinds.get("raw", ""))
    idle = {c: k for k, kinds in have.items() for c in kinds.values() if k not in labels}
    return OutputColumns(driven, idle, dict(labels))


def _where(source: str, row: int, line: int | None) -> str:
    return f"{source}:{line}: row {row}" if line is not None else f"{source}: row {row}"


def _number_text(x: float) -> str:
    return f"{x:g}" if math.isfinite(x) else str(x)


class ChunkChecker:
    """Turns the columns of consecutive chunks into ``(t_s, raw)`` for the replay, checking
    every value; the first bad one is reported with its row (1 = the first data row), its
    line for CSV, and its column."""

    def __init__(self, plan: OutputColumns, source: str) -> None:
        self.plan = plan
        self.source = source
        self.last_t = -math.inf
        self.rows = 0

    def first_error(
        self, cols: dict[str, NDArray[Any]], lines: NDArray[np.int64] | None
    ) -> str | None:
        """The message of the first bad value of the chunk, or None."""
        import numpy as np

        bad: list[tuple[int, int, str, str]] = []  # (row in chunk, column order, column, text)
        order = {c: i for i, c in enumerate(cols)}

        def flag(mask: NDArray[np.bool_], column: str, text: Any) -> None:
            if mask.any():
                r = int(np.argmax(mask))
                bad.append((r, order[column], column, text(r)))

        t = np.asarray(cols["t_s"], dtype=np.float64)
        flag(~np.isfinite(t), "t_s", lambda r: f"expected a finite time (s), got {t[r]}")
        prev = np.concatenate(([self.last_t], t[:-1]))
        flag(
            np.isfinite(t) & np.isfinite(prev) & (t <= prev),
            "t_s",
            lambda r: f"expected a time after the previous row's {prev[r]:g} s, got {t[r]:g} s",
        )
        for c in cols:
            if c == "t_s":
                continue
            v = np.asarray(cols[c], dtype=np.float64)
            pwm = c.startswith("pwm_us_")
            if pwm:
                ok = (v >= PWM_MIN_US) & (v <= PWM_MAX_US) & (v == np.round(v))
                want = "a whole number of microseconds 1000..2000"
            else:
                ok = (v >= 0.0) & (v <= 1.0)
                want = "a number 0..1 (the board's output scale)"
            flag(~ok, c, lambda r, v=v, want=want: f"expected {want}, got {_number_text(v[r])}")
            if c in self.plan.idle:
                k = self.plan.idle[c]
                driven = ", ".join(str(o) for o in sorted(self.plan.labels)) or "none"
                flag(
                    ok & (v != (PWM_MIN_US if pwm else 0.0)),
                    c,
                    lambda r, v=v, k=k, driven=driven, pwm=pwm: (
                        f"{_number_text(v[r])}{' us' if pwm else ''} on output {k}, which "
                        f"drives nothing on the airframe (its outputs: {driven}); an unused "
                        f"output stays at {'1000 us' if pwm else '0'}"
                    ),
                )
        if not bad:
            return None
        r, _, column, text = min(bad)
        line = int(lines[r]) if lines is not None else None
        return f"{_where(self.source, self.rows + r + 1, line)}: {column}: {text}"

    def convert(
        self, cols: dict[str, NDArray[Any]]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(t_s, raw)`` of a chunk that has no error (:meth:`first_error` is None)."""
        import numpy as np

        t = np.asarray(cols["t_s"], dtype=np.float64)
        raw = np.zeros((t.shape[0], N_OUTPUTS))
        for k, c in self.plan.driven.items():
            v = np.asarray(cols[c], dtype=np.float64)
            raw[:, k] = (v - 1000.0) / 1000.0 if c.startswith("pwm_us_") else v
        self.rows += t.shape[0]
        if t.shape[0]:
            self.last_t = float(t[-1])
        return t, raw


# -- readers ---------------------------------------------------------------------------------------
class _OutputsCsv:
    """A CSV outputs log read in blocks of whole lines, as the command logs are
    (:class:`flightmix.logs.CsvReader`'s blocks and fast parsers); a block with a bad
    value is parsed again line by line, so the error names its line."""

    def __init__(self, f: BinaryIO, source: str) -> None:
        from flightmix.logs import CSV_BLOCK_BYTES, CsvReader

        def outputs_header(line: str, source: str, lineno: int) -> list[str]:
            return [c.strip() for c in line.split(",")]  # checked by the plan, named there

        self._r = CsvReader(
            f, source, engine=None, block_bytes=CSV_BLOCK_BYTES, parse_header=outputs_header
        )
        self.source = source
        self.columns = self._r.columns
        self.header_line = self._r._header_line

    def close(self) -> None:
        self._r.close()

    def chunks(self) -> Iterator[tuple[dict[str, NDArray[Any]], Relocate | None]]:
        """``(columns, relocate)`` per block; ``relocate()`` parses the block again line by
        line and gives its columns and each row's line number (for an error message)."""
        for first_line, block in self._r._blocks():
            cols = None
            try:
                cols = (
                    self._r._arrow_columns(block)
                    if self._r.engine == "pyarrow"
                    else self._r._numpy_columns(block)
                )
            except (ValueError, UnicodeDecodeError):
                cols = None
            if cols is None:
                cols, _ = self.exact(first_line, block)
            if len(cols["t_s"]):
                yield cols, functools.partial(self.exact, first_line, block)

    def exact(
        self, first_line: int, block: bytes
    ) -> tuple[dict[str, NDArray[Any]], NDArray[np.int64]]:
        """The block parsed line by line: columns and each row's line number."""
        import numpy as np

        rows: list[list[float]] = []
        lines: list[int] = []
        width = len(self.columns)
        text = block.decode("utf-8", "replace")
        for i, line in enumerate(text.splitlines()):
            if not line.strip():
                continue
            lineno = first_line + i
            fields = line.split(",")
            if len(fields) != width:
                raise CommandFileError(
                    located(
                        self.source,
                        lineno,
                        f"expected {width} fields ({', '.join(self.columns)}), got {len(fields)}",
                    )
                )
            values = []
            for c, f in zip(self.columns, fields, strict=True):
                try:
                    values.append(float(f))
                except ValueError:
                    shown = f.strip()[:40]
                    raise CommandFileError(
                        located(self.source, lineno, f"{c}: expected a number, got {shown!r}")
                    ) from None
            rows.append(values)
            lines.append(lineno)
        a = np.array(rows, dtype=np.float64).reshape(len(rows), width)
        return {c: a[:, j] for j, c in enumerate(self.columns)}, np.array(lines, dtype=np.int64)


class _OutputsArrow:
    """A Parquet or Arrow IPC outputs log, in chunks (the command logs' readers' batching)."""

    def __init__(self, f: BinaryIO, source: str, kind: str) -> None:
        from flightmix.logs import CHUNK_ROWS
        from flightmix.logs._reader_base import need_pyarrow

        pa = need_pyarrow(source, "Parquet" if kind == "parquet" else "Arrow")
        self.source = source
        self._f = f
        self._chunk = CHUNK_ROWS
        self._kind = kind
        self._reader: Any
        try:
            if kind == "parquet":
                import pyarrow.parquet as pq

                self._reader = pq.ParquetFile(f)
                self.columns = list(self._reader.schema_arrow.names)
            else:
                try:
                    self._reader = pa.ipc.open_file(f)
                except pa.ArrowInvalid:
                    f.seek(0)
                    self._reader = pa.ipc.open_stream(f)
                self.columns = list(self._reader.schema.names)
        except (pa.ArrowException, OSError) as exc:
            what = "a Parquet" if kind == "parquet" else "an Arrow IPC"
            raise CommandFileError(f"{source}: not {what} file: {exc}") from None

    def close(self) -> None:
        self._f.close()

    def _batches(self) -> Iterator[Any]:
        r = self._reader
        if self._kind == "parquet":
            for group in range(r.num_row_groups):
                yield from r.iter_batches(batch_size=self._chunk, row_groups=[group])
        elif hasattr(r, "num_record_batches"):
            for i in range(r.num_record_batches):
                yield r.get_batch(i)
        else:
            yield from r

    def chunks(self) -> Iterator[tuple[dict[str, NDArray[Any]], Relocate | None]]:
        """``(columns, None)`` per chunk."""
        import pyarrow as pa

        from flightmix.logs._binary_readers import arrow_columns_of, rechunk

        row = 1
        try:
            for batch in rechunk(self._batches(), self._chunk):
                cols = arrow_columns_of(batch, self.source, row)
                for c, v in cols.items():
                    if v.dtype.kind not in "iuf":
                        raise CommandFileError(
                            f"{self.source}: {c}: expected numbers, got {v.dtype}"
                        )
                yield cols, None
                row += batch.num_rows
        except (pa.ArrowException, OSError) as exc:
            raise CommandFileError(f"{self.source}: cannot read: {exc}") from None


def open_outputs_log(path: str) -> _OutputsCsv | _OutputsArrow:
    """Open an outputs log (the format follows the name, as for ``mix --input``)."""
    import os

    from flightmix.logs import format_of
    from flightmix.textio import open_regular

    kind = format_of(path)
    if kind == "npy":
        raise CommandFileError(f"{path}: .npy is not read for an outputs log: use CSV, Parquet "
                               "or Arrow")  # fmt: skip
    if path == "-":
        return _OutputsCsv(sys.stdin.buffer, "<stdin>")
    fd = open_regular(path, CommandFileError, hint=" (give - to read standard input)")
    f = os.fdopen(fd, "rb")
    try:
        if kind == "csv":
            return _OutputsCsv(f, path)
        return _OutputsArrow(f, path, kind)
    except BaseException:
        f.close()
        raise


# -- the command -----------------------------------------------------------------------------------
def _refuse_closed_loop_options(args: argparse.Namespace) -> None:
    given = [
        ("PARAMS", args.params is not None),
        ("--plot", args.plot is not None),
        ("--monte-carlo", args.monte_carlo is not None),
        ("--variant", args.variant is not None),
        ("--set", bool(args.set)),
        ("--duration", args.duration is not None),
        ("--scenario", args.scenario != "hover"),
        ("--rate-hz", args.rate_hz != 500.0),
        ("--substeps", args.substeps != 2),
        ("--allocator", args.allocator != "firmware"),
        ("--no-check", args.no_check),
        ("--gyro-noise", args.gyro_noise != 0.0),
        ("--gyro-bias", args.gyro_bias != "0,0,0"),
        ("--estimate-delay", args.estimate_delay != 0),
        ("--field-altitude-m", getattr(args, "field_altitude_m", None) is not None),
        ("--air-density", getattr(args, "air_density", None) is not None),
        ("--battery-v", getattr(args, "battery_v", None) is not None),
    ]
    for name, present in given:
        if present:
            raise SimError(
                f"{name} does not go with --outputs-log (an open-loop replay of the board's "
                "outputs: no controller, no mixer, the log's own times)"
            )


def run_replay(args: argparse.Namespace) -> int:
    """Run ``flightmix sim --outputs-log``; returns the exit code."""
    import numpy as np

    from flightmix.atomic import atomic_output
    from flightmix.cli._common import dumps_json
    from flightmix.errors import OutputExistsError
    from flightmix.formats import load_airframe
    from flightmix.model import _actuator_tables as tb
    from flightmix.sim import OpenLoop, sim_vehicle, trace_columns

    _refuse_closed_loop_options(args)
    import os

    if args.output is not None and os.path.lexists(args.output) and not args.force:
        raise OutputExistsError(f"{args.output}: exists; use --force to overwrite (-o)")
    h = 0.0 if args.start_altitude is None else args.start_altitude
    if not (math.isfinite(h) and 0.0 <= h <= 1e5):
        raise SimError(f"--start-altitude: expected 0..100000 m, got {h:g}")
    airframe = load_airframe(args.airframe)
    vehicle = sim_vehicle(airframe)
    labels: dict[int, str] = {}
    for i, out in enumerate(vehicle.rotors[:, tb.R_OUT]):
        labels[int(out)] = f"{vehicle.rotor_labels[i]} (out {int(out)})"
    for j, out in enumerate(vehicle.surfaces[:, tb.S_OUT]):
        labels[int(out)] = f"{vehicle.surface_labels[j]} (out {int(out)})"
    log = open_outputs_log(args.outputs_log)
    try:
        plan = output_columns(log.columns, labels, log.source)
        checker = ChunkChecker(plan, log.source)
        run = OpenLoop(vehicle, h)
        header = ",".join(trace_columns(vehicle.n_rotors)) + "\n"

        def replay(sink: Any) -> None:
            if sink is not None:
                sink.write(header)
            for cols, relocate in log.chunks():
                problem = checker.first_error(cols, None)
                if problem is not None and relocate is not None:
                    exact_cols, lines = relocate()
                    problem = checker.first_error(exact_cols, lines) or problem
                if problem is not None:
                    raise CommandFileError(problem)
                t, raw = checker.convert(cols)
                rows = run.feed(t, raw)
                if sink is not None and rows.shape[0]:
                    np.savetxt(sink, rows, fmt="%.9g", delimiter=",")
            if checker.rows == 0:
                raise CommandFileError(f"{log.source}: no rows: expected one row per time")

        if args.output is not None:
            with atomic_output(args.output, force=args.force) as f:
                replay(f)
        else:
            replay(None)
    finally:
        log.close()
    summary = run.summary()
    names = {
        "mode": "open-loop",
        "airframe": airframe.name,
        "airframe_file": args.airframe,
        "outputs_log": args.outputs_log,
        "outputs": [
            {"output": k, "column": c, "drives": plan.labels[k]} for k, c in plan.driven.items()
        ],
    }
    if args.json:
        print(dumps_json({**names, **summary.to_json()}))
    else:
        print(render_replay(summary, airframe.name, args.outputs_log, plan))
    if summary.diverged_t_s is not None:
        print(
            f"flightmix: warning: the state stopped being finite at t = {summary.diverged_t_s:g} "
            "s: the replay stopped there",
            file=sys.stderr,
        )
    return EXIT_OK


def render_replay(summary: Any, airframe_name: str, source: str, plan: OutputColumns) -> str:
    """The human report of an open-loop replay (units on every number)."""
    s = summary
    f = s.final

    def vec(values: Any, digits: int, scale: float = 1.0) -> str:
        out = []
        for v in values:
            text = f"{scale * v:.{digits}f}"
            out.append(text[1:] if text.startswith("-") and not text.strip("-0.") else text)
        return ", ".join(out)

    step_ms = 1e3 * s.longest_step_s
    rows = [
        f"open-loop replay of {source} on {airframe_name}: {s.rows} rows, "
        f"t = {s.t_start_s:.4f}..{s.t_end_s:.4f} s; RK4, {s.steps} steps of at most "
        f"{1e3 * s.max_step_s:g} ms (longest {step_ms:.4g} ms), each row held to the next",
        "  outputs: " + ", ".join(f"{plan.labels[k]} <- {c}" for k, c in plan.driven.items()),
        f"  start: at rest, level, {s.start_altitude_m:.2f} m up"
        + (" (on the ground)" if s.start_altitude_m == 0.0 else ""),
        f"  final (t = {s.t_end_s:.4f} s): position NED [{vec(f['position_m'], 3)}] m, "
        f"velocity [{vec(f['velocity_m_s'], 3)}] m/s, roll/pitch/yaw "
        f"[{vec(f['euler_rad'], 2, 180.0 / math.pi)}] deg, body rates "
        f"[{vec(f['rates_rad_s'], 3)}] rad/s" + (", on the ground" if f["landed"] else ""),
        f"  altitude {s.min_altitude_m:.3f}..{s.max_altitude_m:.3f} m, "
        f"max tilt {math.degrees(s.max_tilt_rad):.2f} deg",
    ]
    if s.n_touchdowns:
        d = s.touchdowns[0]
        rows.append(
            f"  touchdowns: {s.n_touchdowns} (the first by t = {d.t_s:.4f} s at "
            f"{d.speed_m_s:.3f} m/s)"
        )
    else:
        rows.append("  touchdowns: none")
    rows.append("  no controller, no mixer: an open-loop replay has no verdict")
    return "\n".join(rows)
