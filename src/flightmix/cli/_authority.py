"""``flightmix authority``: the attainable set, what each allocation strategy delivers of it,
and hover after a motor failure.

::

    flightmix authority TARGET [--thrust-fraction F | --thrust-n N | --mass-kg M]
                               [--failed I[,J...]] [--strategy NAME|all] [--json]
                               [--plot FILE.png] [--force]

Exit codes: 0 ok (hover controllable); 1 the analysis ran but the vehicle cannot hover under
control at that thrust; 2 bad input.
"""

from __future__ import annotations

import argparse
from typing import Any

from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK

EXIT_NOT_CONTROLLABLE = EXIT_FOUND_ERROR
_NAMES = ("firmware", "px4", "ardupilot", "betaflight", "optimal")


def _failed(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        try:
            v = int(part.strip())
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected output numbers like 0 or 2,5, got {text!r}"
            ) from None
        if not 0 <= v <= 9:
            raise argparse.ArgumentTypeError(f"output {v} is not a mixer output 0..9")
        out.append(v)
    return sorted(set(out))


def _number(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (v == v and abs(v) != float("inf")) or v < 0:
        raise argparse.ArgumentTypeError(f"expected a finite number >= 0, got {text!r}")
    return v


def _fraction(text: str) -> float:
    v = _number(text)
    if v > 1:
        raise argparse.ArgumentTypeError(f"expected a fraction 0..1, got {text!r}")
    return v


def add_parser(subparsers: Any) -> None:
    """Add the ``authority`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "authority",
        help="the torque authority, the attainable thrust/torque set, how much of it each "
        "allocation strategy delivers, and hover after a motor failure",
        description=(
            "The torque authority of a multirotor (canned mixer, parameter file or airframe "
            "file: what its firmware mixer delivers exactly about each axis at one thrust, "
            "the figures design and plot --authority report), its exact attainable set (what "
            "the best allocation could reach), the fraction of it each allocation strategy "
            "delivers exactly, and whether hover is controllable (Du-Quan-Cai ACAI), "
            "optionally with failed motors."
        ),
    )
    p.add_argument("target", metavar="TARGET", help="canned mixer, parameter file or airframe")
    thrust = p.add_mutually_exclusive_group()
    thrust.add_argument("--thrust-fraction", type=_fraction, metavar="F",
                        help="collective as a fraction of full thrust (default 0.5, or the "
                        "airframe's weight)")  # fmt: skip
    thrust.add_argument("--thrust-n", type=_number, metavar="N",
                        help="collective thrust in newtons (physical mixers)")  # fmt: skip
    thrust.add_argument("--mass-kg", type=_number, metavar="M",
                        help="hover thrust of this mass (physical mixers)")  # fmt: skip
    p.add_argument("--failed", type=_failed, default=[], metavar="I[,J...]",
                   help="board outputs of failed motors (produce nothing)")  # fmt: skip
    p.add_argument("--strategy", choices=(*_NAMES, "all"), default="all",
                   help="allocation strategy to evaluate (default all)")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print JSON instead of a report")
    p.add_argument("--plot", metavar="FILE", help="draw the attainable torque set (.png/.svg/.pdf)")
    p.add_argument("--force", action="store_true", help="overwrite the --plot file")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix authority`` with parsed ``args``; returns the exit code."""
    from flightmix.analysis import analyse, collective_for, vehicle_of_source
    from flightmix.resolve import load_source

    if args.plot is not None:
        from flightmix.plot import check_output

        check_output(args.plot, force=args.force)
    source = load_source(args.target)
    vehicle = vehicle_of_source(source)
    mixer = source.mixer
    assert mixer is not None  # vehicle_of_source refuses a source without one
    # the rotors' names as the picture and every command give them: "lift_fr", else "rotor0"
    af = source.airframe
    rotors = af.rotors if af is not None else ()
    rotor_names = {r.output: r.name or f"rotor{i}" for i, r in enumerate(rotors)}
    fz = collective_for(
        vehicle, thrust_fraction=args.thrust_fraction, thrust_n=args.thrust_n,
        mass_kg=args.mass_kg,
    )  # fmt: skip
    names = _NAMES if args.strategy == "all" else (args.strategy,)
    result = analyse(vehicle, mixer, fz, failed=args.failed, strategies=names,
                     keep_points=1500 if args.plot else 0)  # fmt: skip
    if args.json:
        from flightmix.cli._common import dumps_json

        print(dumps_json(result.to_dict()))
    else:
        print(result.text(rotor_names))
    if args.plot is not None:
        import sys

        from flightmix.cli._common import one_line
        from flightmix.plot import save_attainable_plot

        save_attainable_plot(result, args.plot, force=args.force)
        print(f"wrote {one_line(str(args.plot))}", file=sys.stderr)
    return EXIT_OK if result.hover.controllable else EXIT_NOT_CONTROLLABLE
