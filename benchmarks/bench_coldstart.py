"""Benchmark the first run after an install: ``flightmix mix`` of a 1 M-row CSV and
``flightmix sim`` of the example quad, with numba's cache empty (every kernel compiled).

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_coldstart.py [--repeat 3] [--rows 1000000]

Each run gets a fresh ``NUMBA_CACHE_DIR`` (a new temporary folder), so numba compiles what the
command needs; then the same command runs again on that cache (what every later run costs).
The commands::

    flightmix mix --params examples/params/quad_x.yaml --input cmd.csv --output out.csv
    flightmix design examples/airframes/quad_x.yaml -o quad.yaml      (once, before timing)
    flightmix sim quad.yaml --airframe examples/airframes/quad_x.yaml   (the hover, 10 s)

Target (2-core machine): each cold first run within 15 s. For each run it prints the wall
time, the CPU time of the child (user + system: on a shared machine, what a quiet one would
roughly take as wall time when the work is on one core), the load average before it, and the
kernels numba compiled at the top level with the seconds each took (a numba event listener in
the child; nested kernels are inside their caller's time). The machine may be shared by other
work: the load average says how much.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CHILD_ENV = {
    k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE" and k != "NUMBA_CACHE_DIR"
}
TARGET_S = 15.0

#: Runs ``flightmix`` with a numba listener that writes each top-level compile to stderr.
CHILD = r"""
import sys, time
import numba.core.event as ev
depth = [0]
class Top(ev.Listener):
    def on_start(self, event):
        depth[0] += 1
        if depth[0] == 1:
            self.t0 = time.perf_counter()
    def on_end(self, event):
        depth[0] -= 1
        if depth[0] == 0:
            f = event.data["dispatcher"].py_func
            took = time.perf_counter() - self.t0
            if took >= 0.05:
                sys.stderr.write(f"#compiled {took:.2f} {f.__module__}.{f.__qualname__}\n")
ev.register("numba:compile", Top())
from flightmix.cli import main
sys.exit(main(sys.argv[1:]))
"""


def make_csv(rows: int, path: Path) -> None:
    """A command log (Fx..Qz; Fz from -1 to 0, torques within 0.3), written by numpy."""
    rng = np.random.default_rng(2026)
    cmds = np.zeros((rows, 6), dtype=np.float32)
    cmds[:, 2] = rng.uniform(-1.0, 0.0, rows)
    cmds[:, 3:6] = rng.uniform(-0.3, 0.3, (rows, 3))
    header = "Fx,Fy,Fz,Qx,Qy,Qz"
    np.savetxt(path, cmds, fmt="%.9g", delimiter=",", header=header, comments="")


def timed(args: list[str], cache: Path) -> tuple[float, float, int, list[tuple[float, str]], str]:
    """Run ``flightmix ARGS`` on numba cache ``cache``: wall s, CPU s, exit code, the kernels
    compiled (seconds, name) and the compile note lines flightmix printed."""
    env = {**CHILD_ENV, "NUMBA_CACHE_DIR": str(cache)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", CHILD, *args], capture_output=True, text=True, env=env, check=False
    )
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    kernels, notes = [], []
    for line in proc.stderr.splitlines():
        if line.startswith("#compiled "):
            _, seconds, name = line.split(" ", 2)
            kernels.append((float(seconds), name))
        elif line.strip():
            notes.append(line)
    return wall, cpu, proc.returncode, kernels, "\n".join(notes)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=3, help="cold runs of each command")
    ap.add_argument("--rows", type=int, default=1_000_000, help="rows of the CSV log")
    opts = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="flightmix-coldstart-") as tmp:
        folder = Path(tmp)
        csv = folder / "cmd.csv"
        make_csv(opts.rows, csv)
        quad = folder / "quad.yaml"
        airframe = str(ROOT / "examples/airframes/quad_x.yaml")
        subprocess.run(
            [sys.executable, "-m", "flightmix", "design", airframe, "-o", str(quad)],
            capture_output=True, check=True, env=CHILD_ENV,
        )  # fmt: skip
        commands = {
            f"mix {opts.rows:,}-row CSV": [
                "mix", "--params", str(ROOT / "examples/params/quad_x.yaml"),
                "--input", str(csv), "--output", str(folder / "out.csv"), "--force",
            ],
            "sim hover (quad)": [
                "sim", str(quad), "--airframe", str(ROOT / "examples/airframes/quad_x.yaml"),
            ],
        }  # fmt: skip
        print(f"{os.cpu_count()} cores; target: each cold first run within {TARGET_S:.0f} s")
        for label, args in commands.items():
            for run in range(opts.repeat):
                cache = folder / f"numba-{label.split()[0]}-{run}"
                load = os.getloadavg()[0]
                wall, cpu, code, kernels, notes = timed(args, cache)
                warm_wall, warm_cpu, warm_code, _, _ = timed(args, cache)
                met = "met" if wall <= TARGET_S else "MISSED"
                print(
                    f"{label}, run {run + 1}: cold {wall:5.2f} s wall ({met}), {cpu:5.2f} s CPU, "
                    f"exit {code}; cached {warm_wall:4.2f} s wall, {warm_cpu:4.2f} s CPU, exit "
                    f"{warm_code}; load average before {load:.2f}"
                )
                for seconds, name in kernels:
                    print(f"    compiled {seconds:6.2f} s  {name}")
                for line in notes.splitlines():
                    if "compiling" in line:
                        print(f"    stderr: {line}")


if __name__ == "__main__":
    main()
