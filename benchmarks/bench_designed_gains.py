"""Designed gains: every example multirotor, its own designed file, no ``--set``.

For each example multirotor (``examples/airframes``): ``design_mixer`` (the file
``flightmix design`` writes), the four standard scenarios (hover, roll-step, pitch-step,
yaw-step) measured against the simulator's verdict criteria (issue 20; measured here from the
trace arrays, :func:`criteria_failures`), and a Monte-Carlo of ``--n`` variants (default 100) with
the default :class:`~flightmix.sim.montecarlo.Variation` on hover and roll-step: how many flew.

::

    python benchmarks/bench_designed_gains.py [--n 100] [--workers 2] [--bandwidth-hz 1.5,1]

Exit status 1 when any scenario misses a criterion or any variant crashes.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from flightmix.design.airframe_file import load_airframe
from flightmix.design.design import design_mixer
from flightmix.design.gains import parse_bandwidth
from flightmix.sim.loop import simulate
from flightmix.sim.montecarlo import monte_carlo
from flightmix.sim.scenario import builtin_scenario

ROOT = Path(__file__).resolve().parents[1]
#: The example multirotors the simulator can fly (roscopter's file has no inertia).
EXAMPLES = ("quad_x", "quad_plus", "hex_x", "hex_tilted", "octo_x", "x8", "y6", "quadplane")
SCENARIOS = ("hover", "roll-step", "pitch-step", "yaw-step")


def _held(mask: Any, t: Any, span_s: float) -> bool:
    """``mask`` true without a break for at least ``span_s``."""
    run_start = None
    for k in range(len(t)):
        if mask[k]:
            if run_start is None:
                run_start = t[k]
            if t[k] - run_start >= span_s - 1e-9:
                return True
        else:
            run_start = None
    return False


def criteria_failures(r: Any, scenario: str) -> list[str]:
    """What a flight ``r`` (:class:`~flightmix.sim.loop.SimResult`) of a built-in scenario
    misses of the verdict criteria (issue 20's shared vocabulary); empty when it meets all."""
    out: list[str] = []
    if r.verdict == "crashed" or r.crash_t_s is not None:
        return [f"crashed: {r.reason} at {r.crash_t_s} s"]
    t = r.t_s
    eul = r.euler_rad
    airborne = r.position_m[:, 2] < -0.05
    tilt = np.arccos(np.clip(np.cos(eul[:, 0]) * np.cos(eul[:, 1]), -1.0, 1.0))
    if _held(np.abs(r.rates_rad_s).max(axis=1) > 10.0, t, 0.5):
        out.append("a body rate above 10 rad/s for 0.5 s")
    if _held(tilt > math.radians(60.0), t, 0.5):
        out.append("tilt above 60 deg for 0.5 s")
    sp = r.setpoint
    rows = airborne & np.isfinite(sp[:, 0])
    err = np.where(rows, np.maximum(np.abs(eul[:, 0] - sp[:, 0]), np.abs(eul[:, 1] - sp[:, 1])), 0)
    if _held(err > math.radians(10.0), t, 1.0):
        out.append("an attitude error above 10 deg held for 1 s")
    if scenario == "hover":
        h = -r.position_m[:, 2]
        near = np.abs(h - 2.0) <= 0.3
        t_arm = 0.05
        reach = np.nonzero(near & (t >= t_arm))[0]
        if not reach.size or t[reach[0]] > t_arm + 6.0:
            out.append("did not reach 2 m within 0.3 m within 6 s of arming")
        else:
            after = t >= t[reach[0]]
            if not np.all(near[after]):
                out.append(f"left 2 +- 0.3 m after reaching it (|dh| up to "
                           f"{float(np.abs(h[after] - 2.0).max()):.2f} m)")  # fmt: skip
        if airborne.any() and float(np.degrees(tilt[airborne].max())) > 10.0:
            out.append(f"tilt {float(np.degrees(tilt[airborne].max())):.1f} deg > 10 airborne")
        return out
    col, signal, target = {
        "roll-step": (eul[:, 0], "roll", 0.2),
        "pitch-step": (eul[:, 1], "pitch", 0.2),
        "yaw-step": (r.rates_rad_s[:, 2], "yaw rate", 0.5),
    }[scenario]
    after = t >= 2.0 - 1e-9
    ta, ya = t[after], col[after]
    y0 = float(ya[0])
    frac = (ya - y0) / (target - y0)
    hit = np.nonzero(frac >= 0.9)[0]
    if not hit.size or ta[hit[0]] - 2.0 > 1.0:
        out.append(f"{signal} did not reach 90 % of the step within 1 s")
    overshoot = max(0.0, float(frac.max()) - 1.0)
    if overshoot > 0.4:
        out.append(f"{signal} overshoot {100 * overshoot:.0f} % > 40 %")
    final = float(np.mean(ya[ta >= ta[-1] - 0.5]))
    if abs(final - target) > 0.2 * abs(target):
        out.append(f"{signal} final {final:.3g} not within 20 % of {target:g}")
    return out


def step_figures(r: Any, scenario: str) -> str:
    """Rise (time to 90 %), overshoot and final value of a step flight, as text."""
    if scenario == "hover" or r.verdict == "crashed":
        h = -r.position_m[:, 2]
        return f"final height {h[-1]:.2f} m"
    col, target = {
        "roll-step": (r.euler_rad[:, 0], 0.2),
        "pitch-step": (r.euler_rad[:, 1], 0.2),
        "yaw-step": (r.rates_rad_s[:, 2], 0.5),
    }[scenario]
    after = r.t_s >= 2.0 - 1e-9
    ta, ya = r.t_s[after], col[after]
    frac = (ya - ya[0]) / (target - ya[0])
    hit = np.nonzero(frac >= 0.9)[0]
    t90 = f"{ta[hit[0]] - 2.0:.2f} s" if hit.size else "never"
    return (
        f"90 % at {t90}, overshoot {100 * max(0.0, float(frac.max()) - 1.0):.0f} %, "
        f"final {float(np.mean(ya[ta >= ta[-1] - 0.5])):.3f}"
    )


def _verdict(outcome: Any) -> str:
    """A Monte-Carlo outcome's verdict (older outcomes have only ``flew``)."""
    v = getattr(outcome, "verdict", None)
    return str(v) if v is not None else ("flew" if outcome.flew else "crashed")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100, help="Monte-Carlo variants (default 100)")
    ap.add_argument("--workers", type=int, default=None, help="processes (default every core)")
    ap.add_argument("--bandwidth-hz", default=None, help="as flightmix design --bandwidth-hz")
    ap.add_argument("--only", default=None, help="comma-separated example names")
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
            fails = criteria_failures(r, sc)
            bad += bool(fails)
            verdict = "ok" if not fails else "MISSES: " + "; ".join(fails)
            said = "" if r.verdict == "flew" else f" [sim verdict {r.verdict}: {r.reason}]"
            print(f"  {sc:<10} {verdict:<8} {step_figures(r, sc)}{said}")
        if args.n > 0:
            for sc in ("hover", "roll-step"):
                t0 = time.perf_counter()
                mc = monte_carlo(
                    d.params, af, builtin_scenario(sc), args.n, seed=1, workers=args.workers
                )
                verdicts = [_verdict(o) for o in mc.outcomes]
                crashed = [o for o, v in zip(mc.outcomes, verdicts, strict=True) if v == "crashed"]
                others = [o for o, v in zip(mc.outcomes, verdicts, strict=True)
                          if v not in ("flew", "crashed")]  # fmt: skip
                bad += bool(crashed)
                why = "; ".join(f"#{o.index} {o.reason}" for o in [*crashed, *others][:3])
                print(
                    f"  Monte-Carlo {sc:<10} {mc.n - len(crashed)}/{mc.n} did not crash, "
                    f"{mc.flown}/{mc.n} flew by the sim's verdict"
                    f" ({time.perf_counter() - t0:.0f} s){': ' + why if why else ''}"
                )
        sys.stdout.flush()
    print("all met" if not bad else f"{bad} misses")
    return 0 if not bad else 1


if __name__ == "__main__":
    raise SystemExit(main())
