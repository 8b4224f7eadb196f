"""``flightmix mix``: mix one command (``--u``), or a CSV file of commands (``--input``).

Exit codes: 0 ok; 1 the firmware reports an error; 2 bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from flightmix.cli._common import MIXER_HELP, one_line, print_json, report, resolve_params
from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK, MixerError
from flightmix.model import DEFAULT_AIR_DENSITY

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.firmware import Mixer, MixOutput

EXIT_FIRMWARE_ERROR = EXIT_FOUND_ERROR
#: Batches at least this long show progress on stderr (when it is a terminal).
PROGRESS_ROWS = 200_000

# The names the batch-file code below uses (kept as one function, _mix_file).
_print_json = print_json
_report = report


def add_parser(subparsers: Any) -> None:
    """Add the ``mix`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    mix = subparsers.add_parser("mix", help="mix one command, or a CSV file of commands")
    src = mix.add_mutually_exclusive_group()
    src.add_argument("--params", metavar="FILE", help="a parameter file (rosflight_io format)")
    mix.add_argument(
        "--mixer",
        metavar="MIXER",
        help="the primary mixer (" + MIXER_HELP + "); with --params it sets PRIMARY_MIXER",
    )
    mix.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a parameter (applied last, parsed by its type; repeatable)",
    )
    mix.add_argument(
        "--u",
        metavar="Fx,Fy,Fz,Qx,Qy,Qz[,u6,u7,u8,u9]",
        help="the command (6 or 10 comma-separated numbers)",
    )
    mix.add_argument(
        "--override",
        default="none",
        metavar="none|attitude|throttle|both|INT",
        help=(
            "the firmware's RC override: which rows come from the primary mixer (RC) rather "
            "than the secondary (offboard). none (default): no override, every row from the "
            "secondary (the primary's copy when SECONDARY_MIXER is invalid), as with an "
            "active offboard stream; attitude: Qx..Qz from the primary; throttle: Fx..Fz from "
            "the primary; both: every row from the primary, as on an RC-only board (no "
            "offboard stream sets the inactive bits); INT: the bitfield 0..1023 (0x1DD "
            "attitude, 0x222 throttle)"
        ),
    )
    mix.add_argument("--disarmed", action="store_true", help="mix as a disarmed board")
    mix.add_argument(
        "--battery",
        type=float,
        metavar="VOLTS",
        help="battery voltage for USE_MOTOR_PARAM = 1 (default BATT_VOLT_MAX)",
    )
    mix.add_argument(
        "--rho", type=float, default=DEFAULT_AIR_DENSITY, metavar="KG_PER_M3", help="air density"
    )
    mix.add_argument(
        "--aux",
        action="append",
        default=[],
        metavar="CH:TYPE:VALUE",
        help="aux command on channel CH 0..13, TYPE aux|servo|motor (repeatable)",
    )
    mix.add_argument(
        "--input",
        metavar="FILE",
        help="batch: a command log, one command per row (.csv, .parquet, .arrow, .npy; "
        "- reads CSV from stdin)",
    )
    mix.add_argument(
        "--output",
        metavar="FILE",
        help="batch: where to write the outputs (format from the extension as for --input; "
        "- writes CSV to stdout)",
    )
    mix.add_argument("--force", action="store_true", help="overwrite --output if it exists")
    mix.add_argument("--json", action="store_true", help="print JSON instead of a table")

    mix.set_defaults(run=run)


def _parse_u(text: str) -> list[float]:
    from flightmix.firmware import INPUT_LABELS

    parts = [p.strip() for p in text.split(",")]
    if len(parts) not in (6, 10):
        raise MixerError(
            f"--u: expected 6 or 10 comma-separated values (Fx,Fy,Fz,Qx,Qy,Qz[,u6..u9]), "
            f"got {len(parts)}"
        )
    values = []
    for label, p in zip(INPUT_LABELS, parts, strict=False):
        try:
            x = float(p)
        except ValueError:
            raise MixerError(f"--u: {label}: expected a number, got {p!r}") from None
        if not math.isfinite(x):
            raise MixerError(f"--u: {label}: expected a finite number, got {p!r}")
        values.append(x)
    return values


def _parse_aux(items: Sequence[str]) -> dict[int, tuple[str, float]] | None:
    if not items:
        return None
    aux: dict[int, tuple[str, float]] = {}
    for item in items:
        parts = item.split(":")
        if len(parts) != 3:
            raise MixerError(f"--aux {item!r}: expected CH:TYPE:VALUE, e.g. 4:servo:0.3")
        ch_text, kind, value_text = parts
        try:
            ch = int(ch_text)
            value = float(value_text)
        except ValueError:
            raise MixerError(f"--aux {item!r}: expected CH:TYPE:VALUE, e.g. 4:servo:0.3") from None
        if ch in aux:
            raise MixerError(f"--aux: channel {ch} given twice")
        aux[ch] = (kind, value)
    return aux


def mix_text(out: MixOutput) -> str:
    """The per-channel table of one mix."""
    lines = ["channel  type        raw  pwm_us"]
    for i, (t, r, p) in enumerate(zip(out.types, out.raw, out.pwm_us, strict=True)):
        lines.append(f"{i:>7}  {t:<5}  {float(r):>9.6f}  {int(p):>6}")
    return "\n".join(lines)


def override_text(mixer: Any, override: int | str) -> str:
    """Which mixer the rows of this mix came from, in words (the text output's last line)."""
    from flightmix.firmware import _kernel as kernel
    from flightmix.firmware import parse_override

    which = kernel.matrix_index(parse_override(override))
    force = "primary" if which & 1 else "secondary"
    torque = "primary" if which & 2 else "secondary"
    if mixer.primary is not None and mixer.secondary is mixer.primary:
        copy = " (SECONDARY_MIXER is not a mixer: the secondary is the primary's copy)"
    else:
        copy = ""
    hint = (
        ""
        if which == 3
        else "; an RC-only board (no offboard stream) mixes with the primary: --override both"
    )
    return (
        f"override {override}: Fx..Fz from the {force} mixer, Qx..Qz from the {torque}{copy}{hint}"
    )


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix mix``; returns the exit code (1 when the firmware reports an error)."""
    from flightmix.firmware import Mixer, OutputType

    # 0 V is the firmware's "no battery reading" (an error with USE_MOTOR_PARAM = 1, exit 1).
    if args.battery is not None and not (math.isfinite(args.battery) and args.battery >= 0):
        raise MixerError(f"--battery: expected a voltage of 0 or more, got {args.battery:g}")
    if args.input is not None and args.output is not None:
        _check_batch_paths(args.input, args.output)
    params = resolve_params(args.mixer, args.params, args.set)
    if args.mixer is None and args.params is None and "PRIMARY_MIXER" not in params:
        raise MixerError(
            "give --mixer or --params: without them the board has no mixer (PRIMARY_MIXER = "
            "255) and every output is 0"
        )
    mixer = Mixer(params)
    aux = _parse_aux(args.aux)
    for ch in sorted(aux or {}):
        if ch < len(mixer.output_types) and mixer.output_types[ch] != OutputType.AUX:
            kind = mixer.output_types[ch].name.lower()
            print(
                f"flightmix: warning: --aux {ch}: output {ch} is driven by the mixer ({kind}), "
                "and the board ignores an aux command aimed at it; aux commands reach outputs "
                "whose PRI_MIXER_OUT_i is 0 (aux) and outputs 10..13",
                file=sys.stderr,
            )
    if args.u is None and args.input is None:
        raise MixerError("give --u (one command) or --input CSV (a file of commands)")
    override: int | str = args.override
    if args.battery is None and mixer.uses_motor_model:
        print(
            "flightmix: note: no --battery given: mixing at BATT_VOLT_MAX "
            f"({params.float_value('BATT_VOLT_MAX'):g} V, a full battery)",
            file=sys.stderr,
        )
    if args.input is not None or args.output is not None:
        if args.input is None or args.output is None:
            raise MixerError("batch mode needs both --input CSV and --output CSV")
        if args.u is not None:
            raise MixerError("give either --u (one command) or --input (a file), not both")
        return _mix_file(args, mixer, aux, battery_slips(mixer, args.battery))
    u = _parse_u(args.u) if args.u is not None else [0.0] * 6
    slips = [*battery_slips(mixer, args.battery), *command_slips(mixer, u, override)]
    out = mixer.mix(
        u,
        override=override,
        armed=not args.disarmed,
        battery_voltage=args.battery,
        rho=args.rho,
        aux=aux,
    )
    if args.json:
        data = out.to_json()
        data["warnings"] = [*slips, *data["warnings"]]
        print_json(data)
    else:
        print(mix_text(out))
        print(override_text(mixer, override))
    report([*slips, *out.warnings], out.errors)
    return EXIT_FIRMWARE_ERROR if out.errors else EXIT_OK


#: A --battery above this fraction of BATT_VOLT_MAX is above a full charge: a typo.
BATTERY_ABOVE_FULL = 1.1
#: A --battery below this fraction of BATT_VOLT_MAX is below what a battery sags to in flight
#: (a LiPo cell: about 3.0 V under load against 4.2 V full, 0.71).
BATTERY_BELOW_FLAT = 0.6
#: With a mixer in newtons, an |Fz| of at most 1 that is below this fraction of the motors'
#: full thrust (NUM_MOTORS x T_max) looks like a throttle fraction given in place of newtons.
THROTTLE_FRACTION_OF_MAX = 0.05


def _motor_thrust_up(mixer: Mixer, override: int | str) -> bool:
    """A multirotor mixer in the NED convention: on the multirotor path, and a negative Fz
    drives some motor up (the canned tables' -1 on Fz) under the rows of ``override``."""
    from flightmix.firmware import OutputType

    if not mixer.mixing_enabled or mixer.params.int_value("FIXED_WING"):
        return False
    row = mixer.applied_matrix(override)[2]
    return any(
        t == OutputType.MOTOR and float(row[i]) < 0 for i, t in enumerate(mixer.output_types)
    )


def _in_newtons(mixer: Mixer) -> bool:
    """The mixer takes newtons: a custom primary with USE_MOTOR_PARAM = 1 on a multirotor."""
    from flightmix.params import CUSTOM_MIXER_ID

    return mixer.uses_motor_model and mixer.params.int_value("PRIMARY_MIXER") == CUSTOM_MIXER_ID


def full_thrust(mixer: Mixer) -> float | None:
    """NUM_MOTORS x T_max (N): the full thrust of the motors by the firmware's own formula
    (its RC throttle scale with USE_MOTOR_PARAM = 1) at BATT_VOLT_MAX, or None when the motor
    parameters give none."""
    from flightmix.firmware import max_thrust, round_f32
    from flightmix.model import ROTOR_PARAMS

    names = (*ROTOR_PARAMS, "BATT_VOLT_MAX", "NUM_MOTORS")
    thrust = max_thrust({n: mixer.params.value(n) for n in names}, round_f32(DEFAULT_AIR_DENSITY))
    return thrust if math.isfinite(thrust) and thrust > 0 else None


def log_slips(mixer: Mixer, override: int | str, result: Any) -> list[str]:
    """:func:`command_slips` for a whole log (a :class:`~flightmix.logs._replay.ReplayResult`):
    how many rows have Fz > 0, or a throttle-sized |Fz| on a mixer in newtons."""
    if not result.rows or not _motor_thrust_up(mixer, override):
        return []
    out = []
    if result.downward_rows:
        out.append(
            f"{result.downward_rows} of {result.rows} rows have Fz > 0, which pushes down: the "
            "body frame is NED (z down), so thrust up is a negative Fz"
        )
    thrust = full_thrust(mixer) if _in_newtons(mixer) else None
    if thrust is not None and result.small_fz_rows and THROTTLE_FRACTION_OF_MAX * thrust > 1.0:
        out.append(
            f"this mixer is in N (PRIMARY_MIXER = 11, USE_MOTOR_PARAM = 1): {result.small_fz_rows}"
            f" of {result.rows} rows have 0 < |Fz| <= 1 N, under "
            f"{100 / thrust:.2g} % of the {thrust:.4g} N its motors give at full throttle; "
            "throttle fractions? give Fz in N (hover: -m g, 9.81 N per kg)"
        )
    return out


def command_slips(mixer: Mixer, u: Sequence[float], override: int | str) -> list[str]:
    """Warnings about a command that is likely not the one meant: Fz > 0 (downwards, NED) on a
    multirotor, or a throttle fraction given to a mixer in newtons."""
    fz = float(u[2])
    if not _motor_thrust_up(mixer, override):
        return []
    out = []
    newtons = _in_newtons(mixer)
    unit = " N" if newtons else ""
    if fz > 0:
        hover = "hover is Fz = -m g, 9.81 N per kg" if newtons else "half throttle is Fz = -0.5"
        out.append(
            f"Fz = {fz:+g}{unit} pushes down: the body frame is NED (z down), so thrust up is a "
            f"negative Fz ({hover}); the outputs shown are for a downward push"
        )
    thrust = full_thrust(mixer) if newtons else None
    if thrust is not None and 0 < abs(fz) <= 1 and abs(fz) < THROTTLE_FRACTION_OF_MAX * thrust:
        motors = mixer.params.int_value("NUM_MOTORS")
        out.append(
            f"this mixer is in N (PRIMARY_MIXER = 11, USE_MOTOR_PARAM = 1): Fz = {fz:g} N is "
            f"{100 * abs(fz) / thrust:.2g} % of the {thrust:.4g} N its motors give at full "
            f"throttle (NUM_MOTORS = {motors} x T_max at BATT_VOLT_MAX); a throttle fraction? "
            "give Fz in N (hover: -m g, 9.81 N per kg)"
        )
    return out


def battery_slips(mixer: Mixer, battery: float | None) -> list[str]:
    """Warnings about a --battery that does nothing (a mixer in throttle units) or is far from
    BATT_VOLT_MAX; 0 V (below 1e-4) is the firmware's own error."""
    if battery is None:
        return []
    if not mixer.uses_motor_model:
        why = "FIXED_WING = 1" if mixer.params.int_value("FIXED_WING") else "USE_MOTOR_PARAM = 0"
        return [
            f"--battery {battery:g} V has no effect: with {why} the outputs do not depend on "
            "the battery voltage"
        ]
    full = float(mixer.params.float_value("BATT_VOLT_MAX"))
    if battery < 1e-4 or not full > 0:
        return []
    ratio = battery / full
    if BATTERY_BELOW_FLAT <= ratio <= BATTERY_ABOVE_FULL:
        return []
    if ratio > BATTERY_ABOVE_FULL:
        what = (
            f"{ratio:.3g} x BATT_VOLT_MAX ({full:g} V, the full battery): above a full charge; "
            "a typo?"
        )
    else:
        what = (
            f"{100 * ratio:.2g} % of BATT_VOLT_MAX ({full:g} V, the full battery): below what a "
            "battery sags to in flight (a LiPo cell: 3.0 of 4.2 V); a typo, or a cell's voltage?"
        )
    return [
        f"--battery {battery:g} V is {what} Each motor output "
        f"is the voltage its speed needs over the battery's, so the outputs are "
        f"{1 / ratio:.3g} x those at BATT_VOLT_MAX (before the firmware's saturation scaling "
        "and the 0..1 limits)"
    ]


def _check_batch_paths(source: str, target: str) -> None:
    """Refuse, before any work, an output that is the input (even with --force) or a directory."""
    import os

    if target != "-" and os.path.isdir(target):
        raise MixerError(f"--output {target}: is a directory")
    if source != "-" and target != "-" and os.path.exists(target):
        try:
            same = os.path.samefile(source, target)
        except OSError:
            same = False
        if same:
            raise MixerError(
                f"--input {source} and --output {target} are the same file: "
                "writing it would destroy the input (even with --force)"
            )


def _progress_printer(label: str) -> Any:
    """A replay progress callback printing to stderr on a terminal (for long logs), or None."""
    if not sys.stderr.isatty():
        return None

    class Show:
        shown = False

        def __call__(self, done: int, fraction: float | None) -> None:
            if done < PROGRESS_ROWS and not self.shown:
                return
            self.shown = True
            pct = "" if fraction is None else f" ({100 * fraction:.0f}% read)"
            print(f"\r{label} {done} rows{pct}", end="", file=sys.stderr, flush=True)

        def finish(self) -> None:
            if self.shown:
                print(file=sys.stderr)

    return Show()


def _mix_file(
    args: argparse.Namespace,
    mixer: Mixer,
    aux: dict[int, tuple[str, float]] | None,
    slips: Sequence[str] = (),
) -> int:
    from flightmix.logs import replay

    progress = _progress_printer("mixing")
    try:
        result = replay(
            mixer,
            args.input,
            args.output,
            override=args.override,
            armed=not args.disarmed,
            battery_voltage=args.battery,
            rho=args.rho,
            aux=aux,
            force=args.force,
            progress=progress,
        )
    finally:
        if progress is not None:
            progress.finish()
    slips = [*slips, *log_slips(mixer, args.override, result)]
    summary = {
        "rows": result.rows,
        "output": args.output,
        "warnings": [*slips, *result.warnings],
        "errors": list(result.errors),
    }
    if args.json:
        print_json(summary, sys.stderr if args.output == "-" else None)
    else:
        print(f"mixed {result.rows} commands -> {one_line(str(args.output))}", file=sys.stderr)
    report([*slips, *result.warnings], result.errors)
    return EXIT_FOUND_ERROR if result.errors else EXIT_OK
