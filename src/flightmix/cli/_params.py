"""``flightmix params --mixer MIXER [--secondary MIXER] [--set NAME=VALUE] -o FILE [--force]``:
write the parameters a board holds after selecting a mixer."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from flightmix.cli._common import (
    MIXER_HELP,
    is_canned,
    one_line,
    parse_sets,
    report,
    secondary_of,
    table_of,
)
from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK


def add_parser(subparsers: Any) -> None:
    """Add the ``params`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    params = subparsers.add_parser(
        "params", help="write the parameters a board holds after selecting a mixer"
    )
    params.add_argument("--mixer", required=True, metavar="MIXER", help=MIXER_HELP)
    params.add_argument(
        "--secondary", metavar="MIXER", help="the secondary mixer (" + MIXER_HELP + ")"
    )
    params.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a parameter (applied last; repeatable)",
    )
    params.add_argument(
        "-o", "--output", required=True, metavar="FILE", help="parameter file to write"
    )
    params.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    params.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix params``; returns the exit code (1 when the firmware would be in error)."""
    from flightmix.firmware import DEFAULT_FAILSAFE_THROTTLE, Mixer, selection_params
    from flightmix.params import load_instructions, load_params, save_params

    primary = table_of(args.mixer)
    secondary = secondary_of(args.secondary) if args.secondary else None
    params = selection_params(primary, secondary)
    if not is_canned(args.mixer):
        # A custom mixer from a file: keep its motor parameters and everything else it holds.
        params = params.merged_over(load_params(args.mixer))
    if "FAILSAFE_THR" not in params:
        params = params.updated({"FAILSAFE_THR": DEFAULT_FAILSAFE_THROTTLE})
    if args.set:
        params = params.updated(parse_sets(args.set))
    mixer = Mixer(params)  # what the firmware would make of it
    warnings = judged(params, args.output)
    save_params(params, args.output, force=args.force)
    print(f"wrote {len(params)} parameters to {one_line(str(args.output))}", file=sys.stderr)
    report([*mixer.init_warnings, *warnings], mixer.init_errors)
    print(load_instructions(args.output), file=sys.stderr)
    return EXIT_FOUND_ERROR if mixer.init_errors else EXIT_OK


def judged(params: Any, output: str) -> list[str]:
    """``flightmix check``'s verdict on a file about to be written: its errors refuse the write
    (a MixerError naming the first), its warnings are returned as lines to print."""
    from flightmix.check import Severity, check_params
    from flightmix.errors import MixerError

    findings = check_params(params)
    errors = [f for f in findings if f.severity == Severity.ERROR]
    if errors:
        raise MixerError(
            f"{output}: not written: flightmix check would reject it: {errors[0].rule}: "
            f"{errors[0].text()}"
        )
    return [f"{f.rule}: {f.text()}" for f in findings if f.severity == Severity.WARNING]
