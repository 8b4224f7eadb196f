"""``flightmix design``: an airframe file in, a complete parameter file and a report out.

::

    flightmix design AIRFRAME [-o params.yaml] [--secondary] [--normalised] [--merge saved.yaml]
                              [--board BOARD] [--set NAME=VALUE ...] [--force] [--json]

The file holds FAILSAFE_THR = 0.9 x the hover stick throttle (0.3 without a hover; a valid
value saved in ``--merge`` is kept unless under half the hover throttle); ``--set`` changes any
parameter (applied last).
A layout whose PWM timer groups would be harmful on ``--board`` is refused with the outputs to
move; after writing, the commands that load the file onto the board are printed.

``--failed I[,J...]``, ``--give-up Qz`` and ``--inverse max-authority`` design the mixer of the
rotors left (:func:`flightmix.design.redesigned`) and print that design's own report:
its matrix, its hover and the torque authority left at the hover thrust of the airframe's mass.
When the rotors left cannot control the axes kept at that thrust nothing is written (exit 1) and
the error names the ``--give-up`` options that would work.

The report (text, or JSON with ``--json``) goes to stdout, warnings to stderr. Exit codes: 0 ok;
1 the design was made but the vehicle cannot hover at its mass, or a redesign was refused (not
controllable); 2 bad input.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from typing import Any

from flightmix.cli._common import dumps_json, one_line, parse_sets
from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK
from flightmix.firmware import BOARDS, DEFAULT_BOARD

EXIT_CANNOT_HOVER = EXIT_FOUND_ERROR


def add_parser(subparsers: Any) -> None:
    """Add the ``design`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "design",
        help="design a custom mixer from an airframe file (geometry, motors, propellers)",
        description=(
            "Design a custom ROSflight mixer (PRIMARY_MIXER = 11) from an airframe file "
            "(flightmix format or roscopter's multirotor_frame_config.yaml) and write the "
            "complete parameter set: the mixer, its header and the motor parameters it was "
            "computed with."
        ),
    )
    p.add_argument("airframe", metavar="AIRFRAME", help="airframe file (YAML)")
    p.add_argument(
        "-o", "--output", metavar="FILE", help="parameter file to write (rosflight_io format)"
    )
    p.add_argument(
        "--secondary",
        action="store_true",
        help="make it the secondary mixer (SECONDARY_MIXER = 11, SEC_MIXER_a_b)",
    )
    p.add_argument(
        "--normalised",
        "--normalized",
        action="store_true",
        help="throttle-fraction units like the canned mixers (USE_MOTOR_PARAM = 0)",
    )
    p.add_argument(
        "--merge",
        metavar="SAVED",
        help="a parameter file saved from the board (param_save_to_file): keep its other values",
    )
    p.add_argument(
        "--board",
        default=DEFAULT_BOARD,
        choices=sorted(BOARDS),
        help=f"the flight controller whose PWM timer groups the header must respect "
        f"(default {DEFAULT_BOARD}, as check)",
    )
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a parameter (applied last; repeatable), e.g. FAILSAFE_THR=0.4 "
        "(default 0.9 x hover)",
    )
    p.add_argument("--force", action="store_true", help="overwrite FILE if it exists")
    p.add_argument("--json", action="store_true", help="print the report as JSON")
    # authority options (issue 9): the logic is flightmix.design._degraded
    p.add_argument(
        "--inverse",
        choices=("pinv", "max-authority"),
        default="pinv",
        help="the right inverse to write: the pseudo-inverse, or the one that "
        "delivers exactly the most torque at hover under the firmware's saturation",
    )
    p.add_argument(
        "--failed",
        default="",
        metavar="I[,J...]",
        help="design for the rotors left when those on these board outputs have failed "
        "(refused, exit 1, if they cannot control the vehicle at hover)",
    )
    p.add_argument(
        "--give-up",
        action="append",
        default=[],
        choices=("Qz",),
        dest="give_up",
        help="reduced-attitude mixer: keep thrust, roll, pitch; let yaw spin",
    )
    p.add_argument(
        "--bandwidth-hz",
        default=None,
        metavar="ROLLPITCH[,YAW]",
        help="target bandwidth of the designed controller gains, Hz (default: the highest "
        "the motor lag and torque authority allow; docs/gains.md)",
    )
    p.set_defaults(run=run)


def _bandwidth(args: argparse.Namespace) -> tuple[float | None, float | None]:
    """``--bandwidth-hz`` parsed (flightmix.design._gains.parse_bandwidth)."""
    from flightmix.design import parse_bandwidth

    text = getattr(args, "bandwidth_hz", None)
    return parse_bandwidth(text) if text else (None, None)


def _check_findings(
    params: Any, airframe: Any, board: str, already: list[str], degraded: Any = None
) -> list[str]:
    """What ``flightmix check --airframe`` would say of the file being written, errors and
    warnings (the design's own file passes; ``--set`` and ``--merge`` can change that). A
    degraded design is checked as ``check --failed I --give-up Qz`` checks it: against the
    airframe without its failed rotors."""
    from flightmix.check import Severity, check_params

    if degraded is None:
        found = check_params(params, board=board, airframe=airframe)
    else:
        from flightmix.check import declare

        failed = [o for _, o in degraded.failed]
        declared = declare(airframe, params, failed=failed, give_up=degraded.give_up)
        found = declared.excuse(check_params(params, board=board, airframe=declared.expected))
    out = []
    for f in found:
        if f.severity == Severity.INFO:
            continue
        line = f"check: {f.severity.value} {f.rule}: {f.message}; {f.fix}"
        if line not in already and line not in out:
            out.append(line)
    return out


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix design`` with parsed ``args``; returns the exit code."""
    from flightmix.design import MERGE_ADVICE, MERGED_NOTE, design_mixer
    from flightmix.formats import load_airframe
    from flightmix.params import load_params, save_params

    airframe = load_airframe(args.airframe)
    degraded = _redesign(args, airframe)
    if degraded is not None and degraded.refused is not None:
        if args.json:
            print(dumps_json({"refused": degraded.refused, "output": None,
                              "failed": [o for _, o in degraded.failed],
                              "give_up": list(degraded.give_up)}))  # fmt: skip
        print(f"flightmix: error: {degraded.refused}", file=sys.stderr)
        print("flightmix: note: nothing written", file=sys.stderr)
        return EXIT_FOUND_ERROR
    if degraded is not None:
        design = degraded.design
    else:
        design = design_mixer(
            airframe,
            normalised=args.normalised,
            secondary=args.secondary,
            board=args.board,
            bandwidth_hz=_bandwidth(args),
        )
    params = design.params
    warnings = list(design.warnings)
    if degraded is not None:
        warnings.extend(degraded.loud)
    if args.merge is not None:
        params, extra = design.merged_into(load_params(args.merge))
        # The design was checked against the saved primary: no advice to --merge.
        said = tuple(w.replace(MERGE_ADVICE, MERGED_NOTE) for w in design.warnings)
        design = dataclasses.replace(design, warnings=said)
        warnings = [*said, *warnings[len(said) :], *extra]
    if args.set:
        params = params.updated(parse_sets(args.set))
    warnings.extend(_check_findings(params, airframe, args.board, warnings, degraded))
    if args.output is not None:
        save_params(params, args.output, force=args.force)
    report = design.report if degraded is None else degraded.report
    if args.json:
        data = report.to_dict()
        data["warnings"] = warnings
        data["output"] = args.output
        data["merged_from"] = args.merge
        data["parameter_count"] = len(params)
        if degraded is not None:
            data["redesign"] = {**degraded.data, "notes": list(degraded.notes)}
        print(dumps_json(data))
    else:
        print(report.text(with_warnings=False))  # the warnings go to stderr, once
    for w in warnings:
        print(f"flightmix: warning: {w}", file=sys.stderr)
    _print_what_was_written(args, params, degraded)
    hover = report.hover
    return EXIT_CANNOT_HOVER if hover is not None and not hover.feasible else EXIT_OK


def _print_what_was_written(args: argparse.Namespace, params: Any, degraded: Any) -> None:
    """On stderr: the file written (and, for a degraded mixer, the check to run on it, then how
    to load it on the board), or that nothing was written."""
    from flightmix.params import load_instructions

    if args.output is not None:
        merged = f" (merged into {args.merge})" if args.merge else ""
        print(
            f"wrote {len(params)} parameters to {one_line(str(args.output))}{merged}",
            file=sys.stderr,
        )
        if degraded is not None and (degraded.failed or degraded.give_up):
            declared = "".join(
                [
                    f" --failed {','.join(str(o) for _, o in degraded.failed)}"
                    if degraded.failed
                    else "",
                    *(f" --give-up {a}" for a in degraded.give_up),
                ]
            )
            print(
                f"check it as the degraded mixer it is: flightmix check "
                f"{one_line(str(args.output))} --airframe {one_line(str(args.airframe))}"
                f"{declared}",
                file=sys.stderr,
            )
        print(load_instructions(args.output), file=sys.stderr)
    else:
        print(
            "flightmix: note: nothing written: give -o FILE to write the parameter file",
            file=sys.stderr,
        )


def parse_failed(text: str) -> list[int]:
    """``--failed I[,J...]``: board output numbers, sorted, without repeats.

    >>> parse_failed("5, 2,2")
    [2, 5]

    Raises
    ------
    AuthorityError
        Not a list of output numbers.
    """
    from flightmix.errors import AuthorityError

    try:
        return sorted({int(x) for x in text.split(",") if x.strip()})
    except ValueError:
        raise AuthorityError(f"--failed: expected output numbers like 0 or 2,5, got "
                             f"{one_line(text)!r}") from None  # fmt: skip


def _redesign(args: argparse.Namespace, airframe: Any) -> Any:
    """``--inverse``, ``--failed``, ``--give-up``: :func:`flightmix.design._degraded.
    redesigned` (``None`` when none is given)."""
    if args.inverse == "pinv" and not args.failed and not args.give_up:
        return None
    from flightmix.design import redesigned
    from flightmix.errors import AuthorityError

    if args.secondary:
        raise AuthorityError("--inverse, --failed and --give-up design a primary mixer only")
    failed = parse_failed(args.failed)
    return redesigned(
        airframe,
        failed=failed,
        give_up=args.give_up,
        inverse=args.inverse,
        normalised=args.normalised,
        board=args.board,
        bandwidth_hz=_bandwidth(args),
    )
