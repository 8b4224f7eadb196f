"""``flightmix check PARAMS [--airframe AIRFRAME] [--board BOARD] [--json] [--failed I[,J...]]
[--give-up Qz]``.

``--failed`` and ``--give-up`` declare a degraded mixer (``flightmix design --failed I
--give-up Qz``): it is compared with the airframe file without the failed rotors, and a
given-up axis's missing authority is information. Without them a rotor whose output the mixer
does not drive is an error, as always.

Exit codes: 0 no error (warnings and info allowed), 1 at least one error, 2 bad input (a file
that is not a parameter list, an unknown airframe or board), with one line on stderr.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from flightmix.cli._common import dumps_json
from flightmix.firmware import BOARDS, DEFAULT_BOARD
from flightmix.params import CANNED_NAMES


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``check`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        "check",
        help="find the mistakes in a parameter file before the vehicle is armed",
        description=(
            "Check a parameter file as the board would load it: every finding has a rule id, a "
            "severity and a one-line fix. Exit 0 without errors, 1 with, 2 on bad input."
        ),
    )
    parser.add_argument("params", metavar="PARAMS", help="a parameter file (rosflight_io format)")
    parser.add_argument(
        "--airframe",
        metavar="AIRFRAME",
        help=f"compare with an airframe: a layout ({', '.join(CANNED_NAMES[1:])}) or an "
        "airframe file",
    )
    parser.add_argument(
        "--board",
        choices=list(BOARDS),
        default=DEFAULT_BOARD,
        help=f"the flight controller (default {DEFAULT_BOARD})",
    )
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.add_argument(
        "--failed",
        default="",
        metavar="I[,J...]",
        help="the rotors on these board outputs have failed (with --airframe FILE): compare "
        "with the airframe without them, as flightmix design --failed made the mixer",
    )
    parser.add_argument(
        "--give-up",
        action="append",
        default=[],
        choices=("Qz",),
        dest="give_up",
        help="the mixer gives up this axis on purpose (flightmix design --give-up): its "
        "missing authority is information, not an error",
    )
    parser.set_defaults(run=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix check``; returns the exit code (0 no error, 1 errors)."""
    from flightmix.check import check_file, render_text, use_colour

    declared = _declared(args) if args.failed or args.give_up else None
    if declared is None:
        report = check_file(args.params, board=args.board, airframe=args.airframe)
    else:
        from dataclasses import replace

        report = check_file(args.params, board=args.board, airframe=declared.expected)
        report = replace(report, findings=tuple(declared.excuse(report.findings)))
    if args.json:
        sys.stdout.write(dumps_json(report.to_json()) + "\n")
    else:
        print(render_text(report, colour=use_colour(sys.stdout)))
    return report.exit_code


def _declared(args: argparse.Namespace) -> Any:
    """``--failed``/``--give-up``: the declaration (:func:`flightmix.check._declared.
    declare`) against the airframe file without the failed rotors."""
    from flightmix.analysis import failed_airframe
    from flightmix.check import CheckInputError, declare, expected_airframe, scan_file
    from flightmix.cli._design import parse_failed
    from flightmix.firmware import CANNED_NAMES as LAYOUT_NAMES

    failed = parse_failed(args.failed)
    if args.airframe is None or args.airframe in LAYOUT_NAMES:
        given = (
            "no --airframe"
            if args.airframe is None
            else f"--airframe {args.airframe} is a layout name"
        )
        raise CheckInputError(
            f"--failed/--give-up: {given}; give --airframe FILE, the airframe file the "
            "mixer was designed from (flightmix design FILE --failed I)"
        )
    model = expected_airframe(args.airframe).airframe
    if model is None:  # pragma: no cover - an airframe file always has its model
        raise CheckInputError(f"--airframe {args.airframe}: not an airframe file")
    failed_airframe(model, failed, args.give_up)  # a bad --failed before the file is read
    return declare(model, scan_file(args.params).params, failed=failed, give_up=args.give_up)
