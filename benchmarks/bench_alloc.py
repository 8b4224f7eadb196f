"""Benchmark the allocation strategies and ``flightmix authority``.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_alloc.py [--rows 100000] [--repeat 5]

Targets (2-core machine): per-call ``allocate`` of ``optimal`` <= 50 us for an octo, the other
strategies <= 10 us; batch throughput reported; a full ``flightmix authority octo_x --strategy
all`` <= 2 s (wall clock, in a fresh process: includes importing numpy, scipy and the kernel).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time
import timeit

import numpy as np

from flightmix.alloc import STRATEGY_NAMES, strategy
from flightmix.analysis import sample_polytope, torque_slice, zonotope_halfspaces
from flightmix.firmware import canned_mixer
from flightmix.model import thrust_torque_rows


def rows_of(name: str) -> np.ndarray:
    e = np.asarray(canned_mixer(name).effectiveness, dtype=np.float64)[:6]
    cols = [i for i in range(e.shape[1]) if np.any(e[:, i] != 0)]
    return thrust_torque_rows(e[:, cols])


def wanted(w: np.ndarray, n: int) -> np.ndarray:
    """Half attainable, half 1.5 x the attainable torques at half thrust."""
    fz = -0.5 * float(np.abs(w[0]).sum())
    sl = torque_slice(zonotope_halfspaces(w, 0.1, 1.0), fz)
    pts = sample_polytope(sl.halfspaces, sl.vertices, n, seed=3)
    pts[n // 2 :] *= 1.5
    return np.hstack([np.full((n, 1), fz), pts])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rows", type=int, default=100_000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"{'frame':8s} {'strategy':10s} {'one call (us)':>14s} {'batch (M/s)':>12s}")
    for frame in ("quad_x", "hex_x", "octo_x"):
        w = rows_of(frame)
        batch = wanted(w, args.rows)
        for name in STRATEGY_NAMES:
            a = strategy(name, w, 0.1, 1.0)
            first = batch[:200]
            for b in first:  # warm up: compiled paths, caches, the CPU's clock
                a.allocate(b)
            a.allocate_batch(first)  # the batch kernel's compile (or cache load) too
            one = [
                timeit.timeit(lambda a=a, first=first: [a.allocate(b) for b in first], number=1)
                / 200
                for _ in range(args.repeat)
            ]
            times = []
            for _ in range(args.repeat):
                t0 = time.perf_counter()
                a.allocate_batch(batch)
                times.append(time.perf_counter() - t0)
            rate = args.rows / statistics.median(times) / 1e6
            print(f"{frame:8s} {name:10s} {1e6 * statistics.median(one):14.1f} {rate:12.2f}")
    walls = []
    for _ in range(3):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "flightmix", "authority", "octo_x", "--strategy",
                        "all", "--json"], check=True, capture_output=True)  # fmt: skip
        walls.append(time.perf_counter() - t0)
    print(f"flightmix authority octo_x --strategy all: {statistics.median(walls):.2f} s "
          "(fresh process, median of 3)")  # fmt: skip


if __name__ == "__main__":
    main()
