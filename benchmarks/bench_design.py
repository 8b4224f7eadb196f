"""Benchmark the mixer design: ``design_mixer`` (maths, parameters, hover through the
firmware-equivalent mixer, authority) and the text report, for an 8-rotor airframe.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_design.py [--runs 200]

Figures are wall-clock medians over ``--runs`` runs after a warm-up (the numba kernel is loaded
once); run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import flightmix
from flightmix.formats import load_airframe

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "airframes"


def _median_ms(fn: object, runs: int) -> tuple[float, float]:
    assert callable(fn)
    fn()  # warm up
    times = []
    for _ in range(runs):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times) * 1e3, min(times) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200, help="timed runs of each figure")
    args = parser.parse_args()

    for name in ("octo_x", "x8"):
        path = EXAMPLES / f"{name}.yaml"
        airframe = load_airframe(path)
        print(f"{name} ({len(airframe.rotors)} rotors), median / best of {args.runs} runs:")
        rows = [
            ("load_airframe (YAML file)", lambda p=path: load_airframe(p)),
            ("design_mixer, physical", lambda a=airframe: flightmix.design_mixer(a)),
            (
                "design_mixer + report.text(), physical",
                lambda a=airframe: flightmix.design_mixer(a).report.text(),
            ),
            (
                "design_mixer + report.to_dict(), physical",
                lambda a=airframe: flightmix.design_mixer(a).report.to_dict(),
            ),
            (
                "design_mixer + report.text(), normalised",
                lambda a=airframe: flightmix.design_mixer(a, normalised=True).report.text(),
            ),
        ]
        for label, fn in rows:
            median, best = _median_ms(fn, args.runs)
            print(f"  {label:<44} {median:8.3f} ms  (best {best:.3f} ms)")


if __name__ == "__main__":
    main()
