"""``flightmix warmup``: compile every kernel variant once, so that no later run waits.

::

    flightmix warmup [--json]

numba compiles each kernel variant on its first use after an install and keeps it in its
on-disk cache. A command compiles only what it needs, and the parallel (all-core) variants of
the batch mixer and the CSV formatter not at all: it runs their serial twins (the same bits)
until they are cached (:mod:`flightmix.jit`). This command compiles everything: the single
mix; the batch serially and on all cores, for float32 and float64 commands, writable or
read-only; the CSV formatter; the simulator (physics, controller and mixer: a hover of a
quad); the PX4, ArduPilot and Betaflight allocators. It prints how long each took, in seconds
(milliseconds when it was cached already). Exit code 0.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Callable
from functools import partial
from typing import Any

#: A quad for the simulator's warm-up (the example airframe's figures).
_QUAD = """\
flightmix_airframe: 1
name: warmup-quad
mass_kg: 1.6
battery_max_v: 16.8
air_density: 1.225
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, arm_m: 0.225, angle_deg: 45, spin: CCW}
  - {output: 1, arm_m: 0.225, angle_deg: 135, spin: CW}
  - {output: 2, arm_m: 0.225, angle_deg: 225, spin: CCW}
  - {output: 3, arm_m: 0.225, angle_deg: 315, spin: CW}
inertia_kg_m2: [0.015, 0.015, 0.028]
motor_time_constant_s: 0.03
"""

#: Below this (seconds), a variant was loaded from numba's cache rather than compiled.
CACHED_BELOW_S = 0.5


def add_parser(subparsers: Any) -> None:
    """Add the ``warmup`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "warmup",
        help="compile every kernel variant now (numba's cache) instead of on first use",
        description=(
            "Compile (or load from numba's on-disk cache) every kernel variant: mixing, "
            "batch replays on all cores, the CSV formatter, the simulator and the "
            "allocators, and print how long each took."
        ),
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(run=run)


def warm_up_all() -> list[tuple[str, float]]:
    """Compile (or load) every kernel variant, the parallel ones included; returns
    (variant, seconds) for each, in the order they were done."""
    from flightmix import jit
    from flightmix.logs import warm_up

    jit.compile_parallel(True)
    try:
        done = warm_up()
    finally:
        jit.compile_parallel(False)
    return done + warm_up_rest()


def warm_up_rest() -> list[tuple[str, float]]:
    """The kernels :func:`flightmix.logs.warm_up` leaves out: the simulator and the
    allocators; (variant, seconds) for each."""
    done = _timed("simulator (hover of a quad)", _fly)
    for name in ("px4", "ardupilot", "betaflight"):
        done.extend(_timed(f"allocator {name}", partial(_allocate, name)))
    return done


def _timed(name: str, fn: Callable[[], object]) -> list[tuple[str, float]]:
    t0 = time.perf_counter()
    fn()
    return [(name, time.perf_counter() - t0)]


def _fly() -> None:
    from flightmix.design import design_mixer
    from flightmix.formats import loads_airframe
    from flightmix.sim import builtin_scenario, simulate

    airframe = loads_airframe(_QUAD, "<warmup quad>")
    scenario = builtin_scenario("hover")
    simulate(design_mixer(airframe).params, airframe, scenario, rate_hz=500.0)


def _allocate(name: str) -> None:
    import numpy as np

    from flightmix.alloc import strategy
    from flightmix.firmware import canned_mixer

    table = canned_mixer("quad_x")
    motors = [j for j in range(table.matrix.shape[1]) if np.any(table.matrix[:, j])]
    b = np.linalg.pinv(table.matrix[:6, motors].astype(np.float64).T)  # effectiveness (6, n)
    alloc = strategy(name, b, np.zeros(len(motors)), np.ones(len(motors)))
    alloc.allocate(np.array([-0.5, 0.1, 0.0, 0.0]))  # Fz, Qx, Qy, Qz
    alloc.allocate_batch(np.array([[-0.5, 0.1, 0.0, 0.0]]))  # and its batch kernel


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix warmup``; returns the exit code."""
    from flightmix.jit import HAVE_JIT

    done = warm_up_all()
    if args.json:
        data = {
            "jit": HAVE_JIT,
            "variants": [
                {
                    "name": n,
                    "seconds": round(t, 4),
                    "cached": None if n == "load numba" else t < CACHED_BELOW_S,
                }
                for n, t in done
            ],
            "total_seconds": round(sum(t for _, t in done), 4),
        }
        print(json.dumps(data, indent=2))
        return 0
    if not HAVE_JIT:
        print("numba is not in use (not installed, or FLIGHTMIX_NO_JIT is set): nothing to compile")
    width = max(len(n) for n, _ in done)
    print(f"{'variant':<{width}}  {'time':>9}  how")
    for name, seconds in done:
        how = "from numba's cache" if seconds < CACHED_BELOW_S else "compiled"
        how = "" if name == "load numba" else how
        print(f"{name:<{width}}  {seconds:7.3f} s  {how}")
    print(f"{'total':<{width}}  {sum(t for _, t in done):7.3f} s")
    return 0
