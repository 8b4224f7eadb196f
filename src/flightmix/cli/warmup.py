"""``flightmix warmup``: compile the mixing and CSV kernels once, so that no later run waits.

::

    flightmix warmup [--json]

numba compiles each kernel variant on its first use after an install (single mix; batch serial
and parallel, for float32 and float64 commands, writable or read-only; the CSV formatter) and
keeps it in its on-disk cache. This command does all of that up front and prints how long each
took (milliseconds when it was cached already). Exit code 0.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any


def add_parser(subparsers: Any) -> None:
    """Add the ``warmup`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "warmup",
        help="compile the mixing and CSV kernels now (numba's cache) instead of on first use",
        description=(
            "Compile (or load from numba's on-disk cache) every kernel variant that mix and "
            "batch replays use, and print how long each took."
        ),
    )
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix warmup``; returns the exit code."""
    from flightmix.jit import HAVE_JIT
    from flightmix.logs.replay import warm_up

    done = warm_up()
    if args.json:
        data = {"jit": HAVE_JIT, "variants": [{"name": n, "seconds": round(t, 4)} for n, t in done]}
        print(json.dumps(data, indent=2))
        return 0
    if not HAVE_JIT:
        print("numba is not in use (not installed, or FLIGHTMIX_NO_JIT is set): nothing to compile")
    width = max(len(n) for n, _ in done)
    print(f"{'variant':<{width}}  seconds")
    for name, seconds in done:
        print(f"{name:<{width}}  {seconds:7.3f}")
    print(f"{'total':<{width}}  {sum(t for _, t in done):7.3f}", file=sys.stdout)
    return 0
