"""Benchmark the flight simulator: a 10 s ``hover`` of a quad and of an octo at 500 Hz, and
1,000 Monte-Carlo flights.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_sim.py [--repeat 5] [--flights 1000] [--dask]

Targets on the 2-core machine: a 10 s quad flight in <= 0.2 s in process (50 x real time) and
1,000 flights in <= 60 s. Each figure is given as wall-clock time and as CPU time of this
process (``time.process_time``), because the machine is shared: the CPU figure is what a quiet
machine would show. The Monte-Carlo run uses the local process pool on both cores (wall time;
``--dask`` uses Dask's scheduler instead).
"""

from __future__ import annotations

import argparse
import resource
import statistics
import time
from pathlib import Path

from flightmix.design import design_mixer
from flightmix.formats import load_airframe
from flightmix.sim import builtin_scenario, monte_carlo, simulate

AIRFRAMES = Path(__file__).resolve().parents[1] / "examples" / "airframes"
#: Gains for the physical (N m) mixers flightmix designs (the firmware defaults are too soft).
GAINS = {
    "FAILSAFE_THR": 0.3, "PID_ROLL_ANG_P": 2.0, "PID_PITCH_ANG_P": 2.0, "PID_ROLL_ANG_D": 0.25,
    "PID_PITCH_ANG_D": 0.25, "PID_ROLL_ANG_I": 0.5, "PID_PITCH_ANG_I": 0.5, "PID_YAW_RATE_P": 0.2,
}  # fmt: skip


def _flight(name: str, repeat: int) -> None:
    af = load_airframe(AIRFRAMES / f"{name}.yaml")
    params = design_mixer(af).params.updated(GAINS)
    sc = builtin_scenario("hover")
    r = simulate(params, af, sc)  # compile / load the cache
    walls, cpus = [], []
    for _ in range(repeat):
        w0, c0 = time.perf_counter(), time.process_time()
        r = simulate(params, af, sc)
        cpus.append(time.process_time() - c0)
        walls.append(time.perf_counter() - w0)
    wall, cpu = statistics.median(walls), statistics.median(cpus)
    print(
        f"10 s hover, {name:7s} ({len(af.rotors)} rotors), 500 Hz, {len(r.t_s)} cycles: "
        f"wall {wall * 1e3:6.1f} ms ({10.0 / wall:5.0f} x real time), "
        f"CPU {cpu * 1e3:6.1f} ms ({10.0 / cpu:5.0f} x), verdict {r.verdict}"
    )


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the pool's workers)."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--flights", type=int, default=1000)
    ap.add_argument("--dask", action="store_true")
    args = ap.parse_args()
    _flight("quad_x", args.repeat)
    _flight("octo_x", args.repeat)
    af = load_airframe(AIRFRAMES / "quad_x.yaml")
    params = design_mixer(af).params.updated(GAINS)
    engine = "dask" if args.dask else "local"
    w0 = time.perf_counter()
    c0 = _cpu()
    res = monte_carlo(params, af, builtin_scenario("hover"), args.flights, engine=engine)
    wall = time.perf_counter() - w0
    cpu = _cpu() - c0
    print(
        f"Monte-Carlo, {args.flights} x 10 s quad hover ({engine}, both cores): wall {wall:.1f} s, "
        f"CPU {cpu:.1f} s in all processes ({cpu / 2:.1f} s on 2 idle cores; "
        f"{cpu / 2 * 1000 / args.flights:.0f} s per 1,000), "
        f"{res.flown} flew ({100 * res.fraction:.1f} %)"
    )


if __name__ == "__main__":
    main()
