"""``flightmix diff A.yaml B.yaml [--json]``: what loading B onto a board saved as A changes.

Exit codes: 0 nothing changes, 1 something changes (or B holds names the board does not have),
2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from typing import TYPE_CHECKING, Any

from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK

if TYPE_CHECKING:
    from flightmix.firmware import ParamDiff

EXIT_SAME = EXIT_OK
EXIT_DIFFERENT = EXIT_FOUND_ERROR


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Add the ``diff`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        "diff",
        help="what loading a parameter file onto a board saved as another changes",
        description=(
            "Compare two parameter files as a board would see them: A is what the board holds "
            "(e.g. saved with param_save_to_file or flightmix board pull; names it lacks take the "
            "firmware default), B the file to load. "
            "Lists every parameter that changes, including the board's own side effects (the "
            "SEC_MIXER mirror, a canned PRIMARY_MIXER rewriting the matrix), and summarises the "
            "mixer changes. Exit 0 same, 1 different, 2 bad input."
        ),
    )
    parser.add_argument("board", metavar="A.yaml", help="the parameters the board holds")
    parser.add_argument("file", metavar="B.yaml", help="the parameter file to load onto it")
    parser.add_argument("--json", action="store_true", help="print JSON instead of a table")
    parser.set_defaults(run=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix diff``; returns the exit code."""
    from flightmix.firmware import diff_params
    from flightmix.params import load_params

    board = load_params(args.board)
    file = load_params(args.file)
    result = diff_params(board, file)
    if args.json:
        from flightmix.cli._common import dumps_json

        sys.stdout.write(dumps_json({"board": args.board, "file": args.file, **result.to_json()}))
        sys.stdout.write("\n")
    else:
        print(render_diff(result, f"loading {args.file} onto a board saved as {args.board}"))
    return EXIT_SAME if result.same else EXIT_DIFFERENT


def render_diff(result: ParamDiff, what: str) -> str:
    """The human form of a diff: a table of the changes, then the mixer summary."""
    from flightmix.firmware import format_value

    n = len(result.changes)
    if not n:
        lines = [f"{what} changes nothing"]
    else:
        lines = [f"{what} changes {n} parameter{'s' if n != 1 else ''}:"]
        rows = [("parameter", "before", "after", "cause")]
        rows += [
            (c.name, format_value(c.before), format_value(c.after), c.cause or "the file")
            for c in result.changes
        ]
        widths = [max(len(r[i]) for r in rows) for i in range(3)]
        for r in rows:
            lines.append(
                f"  {r[0]:<{widths[0]}}  {r[1]:>{widths[1]}}  {r[2]:>{widths[2]}}  {r[3]}".rstrip()
            )
    mixer = result.mixer.lines()
    if mixer:
        lines.append("mixer:")
        lines += [f"  {line}" for line in mixer]
    if result.not_on_board:
        lines.append(
            "not on the board (a loader cannot set them): " + ", ".join(result.not_on_board)
        )
    if result.unreachable:
        lines.append("undone by the board's side effects: " + ", ".join(result.unreachable))
    return "\n".join(lines)
