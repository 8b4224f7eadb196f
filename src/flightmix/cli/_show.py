"""``flightmix show MIXER [--json]``: a mixer's header and applied matrix."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from flightmix.cli._common import MIXER_HELP, print_json, table_of
from flightmix.errors import EXIT_OK

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.firmware import MixerTable


def add_parser(subparsers: Any) -> None:
    """Add the ``show`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    show = subparsers.add_parser("show", help="print a mixer's header and applied matrix")
    show.add_argument("mixer", metavar="MIXER", help=MIXER_HELP)
    show.add_argument("--json", action="store_true", help="print JSON instead of a table")
    show.set_defaults(run=run)


def table_text(table: MixerTable) -> str:
    """A readable rendering of a mixer table: header, then the matrix with labelled rows/cols."""
    from flightmix.firmware import INPUT_LABELS, format_matrix

    cols = [f"out{i}" for i in range(len(table.output_types))]
    return f"mixer {table.name} (id {table.id}); matrix rows are inputs, columns outputs\n" + (
        format_matrix(
            table.matrix,
            INPUT_LABELS,
            cols,
            header_rows=[
                ("type", [t.label for t in table.output_types]),
                ("Hz", [f"{r:g}" for r in table.pwm_rate_hz]),
            ],
        )
    )


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix show``; returns the exit code (0)."""
    table = table_of(args.mixer)
    if args.json:
        print_json(table.to_json())
    else:
        print(table_text(table))
    return EXIT_OK
