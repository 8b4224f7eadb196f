"""Benchmark end-to-end log replay: ``flightmix mix --input LOG --output OUT`` in each format.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_replay.py [--rows 1000000 10000000] [--formats csv parquet]

For each size it writes a command log (Fx..Qz, float32 values printed with %.9g in CSV), times
``numpy.loadtxt`` reading that CSV, then runs ``flightmix mix`` as a subprocess for each format
(same format in and out) and reports wall time, peak memory (the child's max RSS) and the ratio
to the loadtxt time, measured in the same run. ``mix_batch`` with ``out=`` at the largest size
is measured in-process (median of 5). ``flightmix warmup`` runs first, so no figure includes
numba compiling. Targets (2-core machine): CSV replay of 1 M rows <= 5 x loadtxt's read time;
Parquet >= 3 x faster than CSV; peak memory at 10 M rows <= 500 MB; mix_batch(out=) at 10 M
rows >= 30 M mixes/s. The machine may be shared: the figures are wall-clock.

The children run without ``PYTHONDONTWRITEBYTECODE`` (set in some sandboxes), so that
flightmix's modules load from their bytecode cache as they do on a user's machine; compiling
them from source added about 0.1 s to every run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
FLIGHTMIX = [sys.executable, "-m", "flightmix"]
CHILD_ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def make_logs(rows: int, folder: Path, formats: list[str]) -> dict[str, Path]:
    rng = np.random.default_rng(2026)
    cmds = np.zeros((rows, 6), dtype=np.float32)
    cmds[:, 2] = rng.uniform(-1.0, 0.0, rows)
    cmds[:, 3:6] = rng.uniform(-0.3, 0.3, (rows, 3))
    paths = {}
    names = ["Fx", "Fy", "Fz", "Qx", "Qy", "Qz"]
    csv = folder / f"cmd{rows}.csv"
    # Written through flightmix's own formatter helpers would hide a bug; use numpy.savetxt.
    np.savetxt(csv, cmds, fmt="%.9g", delimiter=",", header=",".join(names), comments="")
    paths["csv"] = csv
    if "npy" in formats:
        a = np.empty(rows, dtype=[(n, "<f4") for n in names])
        for j, n in enumerate(names):
            a[n] = cmds[:, j]
        paths["npy"] = folder / f"cmd{rows}.npy"
        np.save(paths["npy"], a)
    if "parquet" in formats or "arrow" in formats:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({n: cmds[:, j] for j, n in enumerate(names)})
        if "parquet" in formats:
            paths["parquet"] = folder / f"cmd{rows}.parquet"
            pq.write_table(table, paths["parquet"], row_group_size=1 << 17)
        if "arrow" in formats:
            paths["arrow"] = folder / f"cmd{rows}.arrow"
            with pa.ipc.new_file(paths["arrow"], table.schema) as w:
                for batch in table.to_batches(max_chunksize=1 << 16):
                    w.write_batch(batch)
    return paths


def run_child(argv: list[str]) -> tuple[float, float, float]:
    """Wall seconds, CPU seconds (user + system) and peak RSS (MB) of one child process.

    The peak comes from GNU time (``/usr/bin/time -f %M``): a child forked from this process
    directly would count this process's own memory (the generated logs) as its own.
    """
    # Flush what earlier runs wrote (a 10 M-row CSV output is 1.4 GB): its writeback would
    # otherwise compete with this run's writes and its final fsync.
    os.sync()
    with tempfile.NamedTemporaryFile("r", suffix=".time") as facts:
        t0 = time.perf_counter()
        proc = subprocess.run(
            ["/usr/bin/time", "-f", "%M %U %S", "-o", facts.name, *argv],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False, env=CHILD_ENV,
        )  # fmt: skip
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"{' '.join(argv)} failed: {proc.stderr.decode()}")
        rss_kb, user, system = facts.read().split()[-3:]
        return wall, float(user) + float(system), int(rss_kb) / 1024


def bench_out(rows: int) -> float:
    import flightmix

    mixer = flightmix.Mixer({"PRIMARY_MIXER": 2})
    cmds = np.random.default_rng(1).uniform(-0.5, 0.5, (rows, 6)).astype(np.float32)
    out = mixer.mix_batch(cmds)  # allocates once (and compiles if needed)
    rates = []
    for _ in range(5):
        t0 = time.perf_counter()
        mixer.mix_batch(cmds, out=out)
        rates.append(rows / (time.perf_counter() - t0) / 1e6)
    return statistics.median(rates)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, nargs="+", default=[1_000_000, 10_000_000])
    parser.add_argument("--formats", nargs="+", default=["csv", "parquet", "arrow", "npy"])
    parser.add_argument("--loadtxt-max", type=int, default=10_000_000,
                        help="skip loadtxt above this many rows")  # fmt: skip
    args = parser.parse_args()
    subprocess.run([*FLIGHTMIX, "warmup"], check=True, stdout=subprocess.DEVNULL, env=CHILD_ENV)
    print(f"cores: {os.cpu_count()} (shared with other work: figures are wall-clock)")
    with tempfile.TemporaryDirectory(dir=ROOT / "benchmarks") as tmp:
        folder = Path(tmp)
        for rows in args.rows:
            paths = make_logs(rows, folder, args.formats)
            size = paths["csv"].stat().st_size / 1e6
            loadtxt = None
            if rows <= args.loadtxt_max:
                t0 = time.perf_counter()
                np.loadtxt(paths["csv"], delimiter=",", skiprows=1, dtype=np.float64)
                loadtxt = time.perf_counter() - t0
                print(f"\n{rows:,} rows ({size:.0f} MB of CSV): numpy.loadtxt reads it in "
                      f"{loadtxt:.2f} s")  # fmt: skip
            else:
                print(f"\n{rows:,} rows ({size:.0f} MB of CSV)")
            print(
                f"{'format':8s} {'wall s':>8s} {'CPU s':>7s} {'peak MB':>8s} {'x loadtxt':>10s} "
                f"{'M rows/s':>9s}"
            )
            times, cpus = {}, {}
            for kind in args.formats:
                out = folder / f"out{rows}.{kind}"
                wall, cpu, peak = run_child([*FLIGHTMIX, "mix", "--mixer", "quad_x", "--input",
                                             str(paths[kind]), "--output", str(out)])  # fmt: skip
                out.unlink()
                times[kind], cpus[kind] = wall, cpu
                ratio = f"{wall / loadtxt:10.1f}" if loadtxt else f"{'':10s}"
                print(
                    f"{kind:8s} {wall:8.2f} {cpu:7.2f} {peak:8.0f} {ratio} {rows / wall / 1e6:9.2f}"
                )
            if "csv" in times and "parquet" in times:
                print(
                    f"parquet is {times['csv'] / times['parquet']:.1f} x faster than CSV "
                    f"(wall; {cpus['csv'] / cpus['parquet']:.1f} x in CPU time)"
                )
            for p in paths.values():
                p.unlink()
        top = max(args.rows)
        print(f"\nmix_batch(out=...) at {top:,} rows: {bench_out(top):.1f} M mixes/s (median of 5)")


if __name__ == "__main__":
    main()
