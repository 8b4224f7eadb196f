"""Benchmark the firmware-equivalent controller: ``FlightController.step()`` per call, and a 10 s
flight's worth of steps (5,000 at 500 Hz).

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_controller.py [--repeat 7]

Target: the simulator calls ``step()`` 500 times per simulated second and a 10 s flight must
take <= 0.2 s overall, so the controller's share should be well under that (<= ~10 us per step).
Scenarios timed: a state estimate every step (the hot path); plus an RC frame and an offboard
message every 10th step (50 Hz, as a receiver and a companion computer send them); and an RC
frame with every step (worst case). Figures are wall-clock: run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from flightmix import FlightController, OffboardCommand, RCFrame, StateEstimate, jit

RATE_HZ = 500
SECONDS = 10.0


def _flight(rc_every: int, state_kind: str) -> tuple[float, float]:
    params = {"FAILSAFE_THR": 0.0, "PID_ROLL_RATE_I": 0.1, "PID_ROLL_RATE_D": 0.01}
    fc = FlightController(params)
    fc.arm()
    n = int(RATE_HZ * SECONDS)
    rng = np.random.default_rng(1)
    angles = rng.normal(0.0, 0.05, (n, 5)).tolist()
    states = [StateEstimate(*a) for a in angles] if state_kind == "dataclass" else angles
    rc = RCFrame.centred(1400)
    off = OffboardCommand(2, (0.0, 0.0, 0.55, 0.02, -0.01, 0.1, 0.0, 0.0, 0.0, 0.0))
    dt_us = 1_000_000 // RATE_HZ
    t0 = time.perf_counter()
    c0 = time.process_time()
    for k in range(n):
        t_us = 1_000_000 + k * dt_us
        if rc_every and k % rc_every == 0:
            fc.step(t_us, state=states[k], rc=rc, offboard=off)
        else:
            fc.step(t_us, state=states[k])
    return time.perf_counter() - t0, time.process_time() - c0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    _flight(10, "tuple")  # compile / load the kernel
    n = int(RATE_HZ * SECONDS)
    print(f"numba kernel: {jit.HAVE_JIT}; {n} steps = {SECONDS:g} s at {RATE_HZ} Hz")
    print(f"{'scenario':<52} {'best s':>8} {'median s':>9} {'us/step':>8} {'cpu us/step':>12}")
    for label, rc_every, kind in (
        ("state tuple every step, no RC", 0, "tuple"),
        ("state tuple every step, RC + offboard at 50 Hz", 10, "tuple"),
        ("StateEstimate every step, RC + offboard at 50 Hz", 10, "dataclass"),
        ("state tuple, RC + offboard every step (worst case)", 1, "tuple"),
    ):
        runs = [_flight(rc_every, kind) for _ in range(args.repeat)]
        times = [w for w, _ in runs]
        best, med = min(times), statistics.median(times)
        cpu = min(c for _, c in runs)
        print(f"{label:<52} {best:8.4f} {med:9.4f} {best / n * 1e6:8.2f} {cpu / n * 1e6:12.2f}")


if __name__ == "__main__":
    main()
