"""``flightmix plot SOURCE -o FILE [--authority] [--force]``: draw a mixer, parameters or airframe.

Imports without matplotlib (only the command needs it); without it the command fails with one
line, ``install flightmix[plot]``, and exit code 2.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from flightmix.errors import EXIT_OK, OutputExistsError, PlotError, one_line

#: The subcommand's help, one line.
HELP = "draw a top view of a mixer, parameter file or airframe (PNG, SVG or PDF)"

_SUFFIXES = (".png", ".svg", ".pdf")
#: Accepted PNG resolutions (dots per inch): a gallery picture is about 10 x 13 inches.
MIN_DPI = 10.0
MAX_DPI = 600.0


def add_parser(subparsers: Any) -> None:
    """Add the ``plot`` subcommand to ``flightmix`` 's subparsers."""
    p = subparsers.add_parser(
        "plot",
        help=HELP,
        description=(
            "Draw a top view, nose up: rotors to scale with their name and board output "
            "(rotor0 (out 0)), spin (seen from above), coaxial pairs side by side, tilted "
            "thrust axes, "
            "servos and surfaces. With --authority, add the roll/pitch/yaw torque the mixer "
            "delivers exactly at hover thrust, firmware saturation included."
        ),
    )
    p.add_argument(
        "source",
        metavar="MIXER|PARAMS|AIRFRAME",
        help="a canned mixer name or id 0..10, a parameter file, or an airframe file",
    )
    p.add_argument(
        "-o", "--output", required=True, metavar="FILE", help="picture to write (.png, .svg, .pdf)"
    )
    p.add_argument(
        "--authority", action="store_true", help="add the torque authority at hover thrust"
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.add_argument(
        "--dpi",
        type=float,
        default=100.0,
        metavar="DPI",
        help="PNG resolution, 10 to 600 (default 100)",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Draw ``args.source`` into ``args.output``; returns the exit code (0)."""
    from flightmix.atomic import write_bytes_atomic
    from flightmix.plot import figure_bytes, load_source, render, require_matplotlib

    out = os.fspath(args.output)
    if os.path.isdir(out):
        raise PlotError(f"{out}: is a directory; expected a .png, .svg or .pdf file name")
    suffix = os.path.splitext(out)[1].lower()
    if suffix not in _SUFFIXES:
        raise PlotError(f"{out}: expected a .png, .svg or .pdf file name")
    if not MIN_DPI <= args.dpi <= MAX_DPI:  # also refuses nan
        raise PlotError(
            f"--dpi: expected a number from {MIN_DPI:g} to {MAX_DPI:g}, got {args.dpi:g}"
        )
    parent = os.path.dirname(out) or "."
    if not os.path.isdir(parent):
        raise PlotError(f"{out}: directory {parent} does not exist")
    if not args.force and os.path.lexists(out):
        raise OutputExistsError(f"{out}: exists; use --force to overwrite")
    require_matplotlib()
    source = load_source(args.source)
    drawing = render(source, with_authority=args.authority)
    data = figure_bytes(drawing.figure, suffix[1:], args.dpi)
    write_bytes_atomic(out, data, force=args.force)
    n = len(drawing.layout.rotors)
    what = f"{n} rotor{'s' if n != 1 else ''}"
    if drawing.layout.surfaces:
        what += f", {len(drawing.layout.surfaces)} surfaces"
    print(f"wrote {one_line(str(out))} ({one_line(source.name)}: {what})", file=sys.stderr)
    return EXIT_OK
