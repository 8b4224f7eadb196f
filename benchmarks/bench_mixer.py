"""Benchmark the firmware-equivalent mixer: single ``mix()`` latency, ``mix_batch`` throughput
and peak memory, for quad X and octo X over 1,000,000 commands.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_mixer.py [--rows 1000000] [--repeat 7]

Targets (2-core machine): ``mix()`` <= 5 us; ``mix_batch`` >= 20 million mixes/s with all 14
outputs; peak memory <= 2x the input and output arrays. Run it on a quiet machine: the figures
are wall-clock.
"""

from __future__ import annotations

import argparse
import statistics
import time
import timeit
import tracemalloc

import numpy as np

import flightmix
from flightmix import jit


def bench_single(mixer: flightmix.Mixer, repeat: int) -> tuple[float, float]:
    u = [0.0, 0.0, -0.5, 0.1, -0.05, 0.02]
    mixer.mix(u)  # compile / load the kernel
    number = 20000
    times = timeit.repeat(lambda: mixer.mix(u), number=number, repeat=repeat)
    per_call = [t / number * 1e6 for t in times]
    return min(per_call), statistics.median(per_call)


def bench_batch(
    mixer: flightmix.Mixer, commands: np.ndarray, repeat: int, **kwargs: object
) -> tuple[float, float]:
    warm = {k: v[:100_000] if isinstance(v, np.ndarray) else v for k, v in kwargs.items()}
    mixer.mix_batch(commands[:100_000], **warm)  # type: ignore[arg-type]  # compile, warm up
    rates = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        mixer.mix_batch(commands, **kwargs)
        rates.append(commands.shape[0] / (time.perf_counter() - t0) / 1e6)
    return max(rates), statistics.median(rates)


def peak_memory(mixer: flightmix.Mixer, commands: np.ndarray) -> tuple[float, float]:
    """Peak bytes allocated during one mix_batch, and the input + output array bytes."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    out = mixer.mix_batch(commands)
    peak = tracemalloc.get_traced_memory()[1] - base
    tracemalloc.stop()
    arrays = commands.nbytes + out.raw.nbytes + out.pwm_us.nbytes + out.max_output.nbytes
    return peak / 1e6, arrays / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    commands = np.zeros((args.rows, 10), dtype=np.float32)
    commands[:, 2] = rng.uniform(-1.0, 0.0, args.rows)
    commands[:, 3:6] = rng.uniform(-0.5, 0.5, (args.rows, 3))
    overrides = rng.integers(0, 1024, args.rows)
    print(f"flightmix {flightmix.__version__}; numba JIT: {jit.HAVE_JIT}; rows: {args.rows:,}")
    for name in ("quad_x", "octo_x"):
        mixer = flightmix.Mixer({"PRIMARY_MIXER": flightmix.canned_mixer(name).id,
                                 "SECONDARY_MIXER": 1})  # fmt: skip
        best, med = bench_single(mixer, args.repeat)
        print(f"{name:7s} mix():        best {best:6.2f} us   median {med:6.2f} us   (target <= 5)")
        best, med = bench_batch(mixer, commands, args.repeat)
        print(
            f"{name:7s} mix_batch:    best {best:6.1f} M/s  median {med:6.1f} M/s  (target >= 20)"
        )
        best, med = bench_batch(mixer, commands.astype(np.float64), args.repeat)
        print(f"{name:7s} float64 input:      best {best:6.1f} M/s  median {med:6.1f} M/s")
        best, med = bench_batch(mixer, commands, args.repeat, override=overrides)
        print(f"{name:7s} + per-row override: best {best:6.1f} M/s  median {med:6.1f} M/s")
        peak, arrays = peak_memory(mixer, commands)
        print(f"{name:7s} peak memory:  {peak:6.1f} MB for {arrays:6.1f} MB of input+output arrays "
              f"({peak / arrays:.2f}x; target <= 2x)")  # fmt: skip


if __name__ == "__main__":
    main()
