"""``flightmix convert``: an airframe from one tool's format to another's, through the one
airframe model; and thrust-curve models from one autopilot's to another's.

::

    flightmix convert SRC -o DST [--from FORMAT] [--to FORMAT] [--mass-kg KG] [--battery-v V]
                      [--force] [--json]
    flightmix convert --thrust-curve MODEL --to px4|ardupilot|betaflight [--json]

What a conversion loses goes to stderr as warnings and into ``lost`` of ``--json``. Exit codes:
0 ok; 2 bad input (one line on stderr).
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

FORMAT_NAMES = (
    "flightmix",
    "roscopter",
    "rosflight-sim",
    "px4",
    "ardupilot",
    "betaflight",
    "rosflight",
)


def add_parser(subparsers: Any) -> None:
    """Add the ``convert`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "convert",
        help="convert an airframe between flightmix, roscopter, rosflight_sim, PX4, ArduPilot, "
        "Betaflight and ROSflight formats",
        description=(
            "Convert an airframe file between formats, through flightmix's airframe model. "
            "The input format is detected from the content (--from when it cannot be told); "
            "the output format is --to (or the extension .lua, .params). Whatever the target "
            "cannot hold is reported as lost. With --thrust-curve, fit one thrust-curve model "
            "to another instead."
        ),
    )
    p.add_argument("source", metavar="SRC", nargs="?", help="the file to convert")
    p.add_argument("-o", "--output", metavar="DST", help="the file to write")
    p.add_argument(
        "--from",
        dest="from_",
        choices=FORMAT_NAMES,
        metavar="FORMAT",
        help=f"input format ({', '.join(FORMAT_NAMES)})",
    )
    p.add_argument("--to", choices=FORMAT_NAMES, metavar="FORMAT", help="output format")
    p.add_argument("--force", action="store_true", help="overwrite DST if it exists")
    p.add_argument(
        "--mass-kg",
        type=float,
        default=None,
        metavar="KG",
        help="the vehicle's mass in kg (formats such as PX4 do not hold it; else invented)",
    )
    p.add_argument(
        "--battery-v",
        type=float,
        default=None,
        metavar="V",
        help="the full battery voltage in V (formats such as PX4 do not hold it; else invented)",
    )
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    p.add_argument(
        "--thrust-curve",
        metavar="MODEL",
        help="a thrust-curve model to fit another to: px4:THR_MDL_FAC, "
        "ardupilot:MOT_THST_EXPO[,MOT_SPIN_MIN,MOT_SPIN_MAX], betaflight:thrust_linear, or an "
        "airframe or ROSflight parameter file (its motor model)",
    )
    p.add_argument(
        "--spin-min",
        type=float,
        default=None,
        metavar="X",
        help="MOT_SPIN_MIN for an ArduPilot target (default 0.15)",
    )
    p.add_argument(
        "--spin-max",
        type=float,
        default=None,
        metavar="X",
        help="MOT_SPIN_MAX for an ArduPilot target (default 0.95)",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix convert`` with parsed ``args``; returns the exit code."""
    from flightmix.cli._common import dumps_json
    from flightmix.errors import FormatError

    if args.thrust_curve is not None:
        from flightmix.formats import fit_command

        if args.source is not None or args.output is not None:
            raise FormatError("--thrust-curve: give no SRC or -o (the fit is printed)")
        report = fit_command(args.thrust_curve, args.to, args.spin_min, args.spin_max)
        text = report.pop("text")
        print(dumps_json(report) if args.json else text)
        return 0
    if args.source is None or args.output is None:
        raise FormatError("convert: give SRC and -o DST (or --thrust-curve MODEL --to FORMAT)")
    from flightmix.formats import convert_file

    conversion = convert_file(
        args.source,
        args.output,
        to=args.to,
        from_=args.from_,
        force=args.force,
        mass_kg=args.mass_kg,
        battery_v=args.battery_v,
    )
    from flightmix.formats import companion_path

    second = (
        None
        if conversion.companion is None
        else companion_path(args.output, conversion.companion[0])
    )
    if args.json:
        data = conversion.to_dict()
        data["output"] = args.output
        data["companion"] = second
        print(dumps_json(data))
    else:
        af = conversion.airframe
        print(
            f"{conversion.source} ({conversion.source_format}) -> {args.output} "
            f"({conversion.target_format}): {af.name}, {len(af.rotors)} rotors, "
            f"{len(af.surfaces)} surfaces"
        )
        if second is not None:
            print(f"  also wrote: {second}")
        for item in conversion.notes:
            print(f"  note: {item}")
        for item in conversion.lost:
            print(f"  lost: {item}")
    for item in conversion.lost:
        print(f"flightmix: warning: lost in conversion: {item}", file=sys.stderr)
    for w in conversion.warnings:
        print(f"flightmix: warning: {w}", file=sys.stderr)
    return 0
