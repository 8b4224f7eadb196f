"""Designed gains: every example multirotor, its own designed file, no ``--set``.

For each example multirotor (``examples/airframes``): ``design_mixer`` (the file
``flightmix design`` writes), the four standard scenarios (hover, roll-step, pitch-step,
yaw-step) judged by the simulator's own verdict (:mod:`flightmix.sim._verdict`), and a
Monte-Carlo of ``--n`` variants (default 100, seed ``--seed``) with the default
:class:`~flightmix.sim.Variation` on each of the four: how many flew.

::

    python benchmarks/bench_designed_gains.py [--n 100] [--workers 2] [--bandwidth-hz 1.5,1]

Exit status 1 when any flight or variant does not fly.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from flightmix.design import design_mixer, parse_bandwidth
from flightmix.formats import load_airframe
from flightmix.sim import builtin_scenario, monte_carlo, simulate

ROOT = Path(__file__).resolve().parents[1]
#: The example multirotors the simulator can fly (roscopter's file has no inertia).
EXAMPLES = ("quad_x", "quad_plus", "hex_x", "hex_tilted", "octo_x", "x8", "y6", "quadplane")
SCENARIOS = ("hover", "roll-step", "pitch-step", "yaw-step")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="Monte-Carlo variants (default 100)")
    ap.add_argument("--workers", type=int, default=None, help="processes (default every core)")
    ap.add_argument("--bandwidth-hz", default=None, help="as flightmix design --bandwidth-hz")
    ap.add_argument("--only", default=None, help="comma-separated example names")
    ap.add_argument("--seed", type=int, default=1, help="Monte-Carlo seed (default 1)")
    args = ap.parse_args(argv)
    bw = parse_bandwidth(args.bandwidth_hz) if args.bandwidth_hz else (None, None)
    names = args.only.split(",") if args.only else EXAMPLES
    bad = 0
    for name in names:
        af = load_airframe(ROOT / "examples" / "airframes" / f"{name}.yaml")
        d = design_mixer(af, bandwidth_hz=bw)
        g = d.gains
        assert g is not None
        roll, yaw = g.loop("PID_ROLL_ANG"), g.loop("PID_YAW_RATE")
        print(
            f"{name}: roll/pitch {g.bandwidth_hz[0]:.3g} Hz (ANG P {roll.p:.4g} I {roll.i:.4g} "
            f"D {roll.d:.4g}), yaw {g.bandwidth_hz[1]:.3g} Hz (RATE P {yaw.p:.4g} I {yaw.i:.4g})"
        )
        for sc in SCENARIOS:
            r = simulate(d.params, af, builtin_scenario(sc))
            bad += not r.flew
            steps = "; ".join(
                f"{c.name.split(':')[-1].strip()} {c.value:.3g} {c.unit}"
                for c in r.criteria
                if "step" in c.name and c.value is not None
            )
            print(f"  {sc:<10} {r.verdict}{': ' + str(r.reason) if r.reason else ''}  {steps}")
        if args.n > 0:
            for sc in SCENARIOS:
                t0 = time.perf_counter()
                mc = monte_carlo(
                    d.params, af, builtin_scenario(sc), args.n, seed=args.seed,
                    workers=args.workers,
                )  # fmt: skip
                bad += bool(mc.failures)
                why = "; ".join(f"#{o.index} {o.verdict}: {o.reason}" for o in mc.failures[:3])
                print(
                    f"  Monte-Carlo {sc:<10} {mc.flown}/{mc.n} flew"
                    f" ({time.perf_counter() - t0:.0f} s){': ' + why if why else ''}"
                )
        sys.stdout.flush()
    print("all met" if not bad else f"{bad} misses")
    return 0 if not bad else 1


if __name__ == "__main__":
    raise SystemExit(main())
