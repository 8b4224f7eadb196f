"""``flightmix sim``: fly a parameter set on an airframe's physics before it flies for real.

::

    flightmix sim PARAMS --airframe AIRFRAME [--scenario NAME|FILE] [--duration S]
                  [--rate-hz HZ] [--set NAME=VALUE ...] [--allocator NAME] [-o trace.csv]
                  [--plot FILE.png|.svg] [--json] [--force] [--no-check]
                  [--monte-carlo N [--seed S] [--engine local|dask] [--variant I]]

Exit codes: 0 flew (every variant, with ``--monte-carlo``); 1 any other verdict
(did-not-take-off, lost-control, crashed, not-applicable), the reason on one line; 2 bad input, or
the preflight check found an error (the findings are listed; ``--no-check`` flies anyway).
Top-level imports stay light (argparse and the standard library): the work is in ``run``.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from typing import Any

from flightmix.errors import EXIT_BAD_INPUT, EXIT_FOUND_ERROR, EXIT_OK

HELP = "fly a parameter set in simulation (the firmware's controller and mixer, 6-DOF physics)"

EXIT_FLEW = EXIT_OK
EXIT_CRASHED = EXIT_FOUND_ERROR


def add_parser(subparsers: Any) -> None:
    """Add the ``sim`` subcommand to ``flightmix`` 's subparsers."""
    p = subparsers.add_parser(
        "sim",
        help=HELP,
        description=(
            "Simulate a flight: the firmware-equivalent RC / command manager / controller and "
            "mixer at the IMU rate, driving a 6-DOF rigid body built from the airframe file "
            "(rotors through the motor model, servos, drag, battery, ground). Prints the "
            "verdict (flew, did-not-take-off, lost-control, crashed or not-applicable) with "
            "every criterion it was judged by, and metrics. Before flying, the parameter set is "
            "checked on the airframe (flightmix check's rules)."
        ),
    )
    _add_flight_arguments(p)
    _add_control_arguments(p)
    _add_monte_carlo_arguments(p)
    from flightmix.cli._sim_replay import add_arguments as add_replay_arguments

    add_replay_arguments(p)
    p.add_argument("-o", "--output", metavar="TRACE.csv", help="write the trace (CSV)")
    p.add_argument("--plot", metavar="FILE", help="draw the flight (.png, .svg or .pdf)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--force", action="store_true", help="overwrite output files")
    p.set_defaults(run=run)


def _add_flight_arguments(p: Any) -> None:
    """The flight: parameters, airframe, scenario, what the firmware measures, the rates."""
    p.add_argument(
        "params", metavar="PARAMS", nargs="?",
        help="parameter file (or a canned mixer name); none with --outputs-log",
    )  # fmt: skip
    p.add_argument(
        "--airframe", required=True, metavar="AIRFRAME", help="airframe file (with inertia_kg_m2)"
    )
    p.add_argument(
        "--scenario",
        default="hover",
        metavar="NAME|FILE",
        help="hover, roll-step, pitch-step, yaw-step, drop, motor-failure, or a YAML scenario "
        "file (default hover)",
    )
    p.add_argument("--duration", type=float, metavar="S", help="seconds to fly (default 10)")
    p.add_argument(
        "--field-altitude-m", type=float, metavar="M",
        help="the ground's altitude above sea level: the firmware's barometer gives the "
        "standard-atmosphere air density there (rosflight_sim: 1387 m, 1.070 kg/m^3); default "
        "the airframe's air_density",
    )  # fmt: skip
    p.add_argument(
        "--air-density", type=float, metavar="KG_M3",
        help="the air density the firmware measures (kg/m^3; instead of --field-altitude-m); "
        "the physics keeps the airframe's",
    )  # fmt: skip
    p.add_argument(
        "--battery-v", type=float, metavar="V",
        help="the battery voltage the firmware measures (V, constant; rosflight_sim: 23.0); "
        "default the simulated battery's",
    )  # fmt: skip
    p.add_argument(
        "--rate-hz", type=float, default=500.0, metavar="HZ", help="IMU / control rate (500)"
    )
    p.add_argument(
        "--substeps", type=int, default=2, metavar="N", help="RK4 steps per control cycle (2)"
    )
    p.add_argument(
        "--set", action="append", default=[], metavar="NAME=VALUE", help="set a parameter"
    )


def _add_control_arguments(p: Any) -> None:
    """The sensors the controller reads, the allocator and the preflight check."""
    p.add_argument("--gyro-noise", type=float, default=0.0, metavar="RAD_S", help="gyro noise")
    p.add_argument(
        "--gyro-bias", default="0,0,0", metavar="P,Q,R", help="gyro bias, rad/s (default 0,0,0)"
    )
    p.add_argument(
        "--estimate-delay", type=int, default=0, metavar="CYCLES", help="estimate delay, cycles"
    )
    p.add_argument(
        "--allocator",
        default="firmware",
        metavar="NAME",
        help="what turns the controller's command into motor outputs: firmware (the board's own "
        "mix, default), px4, ardupilot, betaflight or optimal, built from the intact vehicle; "
        "after a motor failure only px4 and optimal are told which motor failed",
    )
    p.add_argument(
        "--no-check",
        action="store_true",
        help="fly even when the preflight check (flightmix check with the airframe) finds errors; "
        "the verdict then says it was flown unchecked",
    )


def _add_monte_carlo_arguments(p: Any) -> None:
    """The Monte-Carlo run: how many variants, seed, engine, one variant again."""
    p.add_argument(
        "--monte-carlo",
        type=int,
        metavar="N",
        help="fly N random variants (mass, inertia, CG, thrust scatter, wind) and count them",
    )
    p.add_argument("--seed", type=int, default=0, metavar="S", help="Monte-Carlo seed (0)")
    p.add_argument(
        "--engine",
        choices=("local", "dask"),
        default="local",
        help="Monte-Carlo engine: local processes (default) or dask (flightmix[dask])",
    )
    p.add_argument(
        "--variant",
        type=int,
        metavar="I",
        help="with --monte-carlo: fly only variant I of that run, with its full report",
    )


def _fail(message: str) -> Any:
    from flightmix.errors import SimError

    return SimError(message)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix sim``; returns the exit code."""
    from flightmix.cli._common import resolve_params
    from flightmix.formats import load_airframe
    from flightmix.sim import SensorModel, check_allocator_name

    if args.outputs_log is not None:
        from flightmix.cli._sim_replay import run_replay

        return run_replay(args)
    if args.params is None:
        raise _fail("PARAMS: missing: the parameter file to fly (or --outputs-log LOG)")
    if args.start_altitude is not None:
        raise _fail("--start-altitude goes with --outputs-log (a scenario sets the start)")
    for label, path in (("-o", args.output), ("--plot", args.plot)):
        if path is not None and os.path.exists(path) and not args.force:
            from flightmix.errors import OutputExistsError

            raise OutputExistsError(f"{path}: exists; use --force to overwrite ({label})")
    if args.plot is not None and os.path.splitext(args.plot)[1].lower() not in (
        ".png",
        ".svg",
        ".pdf",
    ):
        raise _fail(f"--plot {args.plot}: expected a .png, .svg or .pdf file name")
    try:
        check_allocator_name(args.allocator)
    except ValueError as exc:
        raise _fail(f"--{exc}") from None
    many = args.monte_carlo is not None and args.variant is None
    if args.monte_carlo is not None:
        if not 1 <= args.monte_carlo <= 100_000:
            raise _fail(f"--monte-carlo: expected 1..100000 flights, got {args.monte_carlo}")
        if args.variant is not None and not 0 <= args.variant < args.monte_carlo:
            raise _fail(
                f"--variant: expected 0..{args.monte_carlo - 1} (a flight of the run), "
                f"got {args.variant}"
            )
        if many and (args.output is not None or args.plot is not None):
            raise _fail("-o and --plot draw one flight: add --variant I to fly one of the run")
    elif args.variant is not None:
        raise _fail("--variant goes with --monte-carlo N")
    params = resolve_params(args.params, None, args.set)
    airframe = load_airframe(args.airframe)
    scenario = _scenario(args)
    bias = _gyro_bias(args)
    sensors = SensorModel(args.gyro_noise, bias, args.estimate_delay)
    names = {
        "scenario": scenario.name,
        "airframe": airframe.name,
        "airframe_file": args.airframe,
        "params": args.params,
    }
    if many:
        refusal = _preflight(args, params, airframe, scenario, names)
        return _monte_carlo(args, params, airframe, scenario, names) if refusal is None else refusal
    from flightmix.firmware import Mixer

    mixer = Mixer(params)  # the one mixer of the run: checked, then flown
    refusal = _preflight(args, params, airframe, scenario, names, mixer)
    if refusal is not None:
        return refusal
    return _one_flight(args, mixer, airframe, scenario, sensors, names)


def _scenario(args: argparse.Namespace) -> Any:
    from flightmix.sim import BUILTIN, builtin_scenario, load_scenario

    if args.scenario in BUILTIN:
        scenario = builtin_scenario(args.scenario)
    elif os.path.exists(args.scenario) or args.scenario.endswith((".yaml", ".yml")):
        scenario = load_scenario(args.scenario)
    else:
        scenario = builtin_scenario(args.scenario)  # raises: unknown name
    if args.duration is not None:
        if not 0.0 < args.duration <= 3600.0:
            raise _fail(f"--duration: expected 0 < seconds <= 3600, got {args.duration:g}")
        scenario = scenario.with_duration(args.duration)
    sensed = {
        name: value
        for name, value in (
            ("field_altitude_m", args.field_altitude_m),
            ("firmware_air_density", args.air_density),
            ("firmware_battery_v", args.battery_v),
        )
        if value is not None
    }
    if sensed:
        import dataclasses

        from flightmix.errors import ScenarioError

        flag = {"field_altitude_m": "--field-altitude-m", "firmware_air_density": "--air-density",
                "firmware_battery_v": "--battery-v"}  # fmt: skip
        try:
            scenario = dataclasses.replace(scenario, **sensed)
        except ScenarioError as exc:
            text = str(exc)
            for name, option in flag.items():
                text = text.replace(name, option)
            raise _fail(text) from None
    return scenario


def _gyro_bias(args: argparse.Namespace) -> tuple[float, float, float]:
    try:
        bias = tuple(float(v) for v in args.gyro_bias.split(","))
    except ValueError:
        bias = ()
    if len(bias) != 3 or not all(math.isfinite(b) for b in bias):
        raise _fail(f"--gyro-bias {args.gyro_bias!r}: expected three numbers P,Q,R (rad/s)")
    if not (math.isfinite(args.gyro_noise) and args.gyro_noise >= 0.0):
        raise _fail(f"--gyro-noise: expected a number >= 0, got {args.gyro_noise}")
    if not 0 <= args.estimate_delay <= 1000:
        raise _fail(f"--estimate-delay: expected 0..1000 cycles, got {args.estimate_delay}")
    return bias[0], bias[1], bias[2]


def _preflight(
    args: argparse.Namespace,
    params: Any,
    airframe: Any,
    scenario: Any,
    names: dict[str, Any],
    mixer: Any = None,
) -> int | None:
    """Refuse (exit 2, the findings listed) or ground (exit 1) before flying; None: fly."""
    from flightmix.cli._common import dumps_json
    from flightmix.sim import preflight

    pre = preflight(params, airframe, scenario, mixer=mixer)
    for f in pre.warnings:
        print(f"flightmix: warning: preflight check: {f.rule}: {f.text()}", file=sys.stderr)
    if pre.errors and not args.no_check:
        for f in pre.errors:
            where = f"{args.params}:{f.line}" if f.line else args.params
            print(f"{where}: error: {f.rule}: {f.text()}", file=sys.stderr)
        n = len(pre.errors)
        print(
            f"flightmix: error: sim: the preflight check found {n} error{'s' * (n != 1)} in "
            f"{args.params} on the airframe {airframe.name} (listed above): not flown; fix them, "
            "or fly anyway with --no-check",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    if pre.lift is not None and not pre.lift.passed:
        reason = (
            f"the rotors give at most {pre.lift.value:.4g} N upward at full throttle on a full "
            f"battery, less than the weight, {pre.lift.limit:.4g} N ({airframe.mass_kg:g} kg): "
            "not flown"
        )
        if args.json:
            print(dumps_json({
                **names, "verdict": "did-not-take-off", "checked": not args.no_check,
                "reason": reason, "criteria": [pre.lift.to_json()],
            }))  # fmt: skip
        else:
            print(f"{scenario.name} ({airframe.name}): DID-NOT-TAKE-OFF: {reason}")
            print(f"  {_criterion_row(pre.lift)}")
        print(f"flightmix: sim: did-not-take-off: {reason}", file=sys.stderr)
        return EXIT_CRASHED
    return None


def _one_flight(
    args: argparse.Namespace,
    mixer: Any,
    airframe: Any,
    scenario: Any,
    sensors: Any,
    names: dict[str, Any],
) -> int:
    import dataclasses

    from flightmix.cli._common import dumps_json
    from flightmix.sim import SensorModel, simulate

    vehicle, wind = None, (0.0, 0.0, 0.0)
    if args.variant is not None:
        from flightmix.sim import Variation, draw_variant, sim_vehicle

        vary = Variation()
        vehicle, wind, seed = draw_variant(sim_vehicle(airframe), vary, args.seed, args.variant)
        sensors = SensorModel(
            max(sensors.gyro_noise_rad_s, vary.gyro_noise_rad_s),
            sensors.gyro_bias_rad_s,
            sensors.delay_cycles,
            seed,
        )
        names = {**names, "seed": args.seed, "variant": args.variant}
    result = simulate(
        mixer,
        airframe,
        scenario,
        rate_hz=args.rate_hz,
        substeps=args.substeps,
        sensors=sensors,
        allocator=args.allocator,
        vehicle=vehicle,
        wind_ned_m_s=wind,
    )
    if args.no_check:
        result = dataclasses.replace(result, checked=False)
    if args.output is not None:
        from flightmix.sim import write_trace

        write_trace(result, args.output, force=args.force)
    if args.plot is not None:
        import importlib.util

        from flightmix.plot import PlotUnavailableError

        if importlib.util.find_spec("matplotlib") is None:
            raise PlotUnavailableError("--plot needs matplotlib: install flightmix[plot]")
        from flightmix.plot import save_trace_plot

        save_trace_plot(result, args.plot, force=args.force)
    if args.json:
        print(dumps_json({**names, **result.to_json()}))
    else:
        print(render_text(result, airframe.name))
    for w in result.warnings:
        print(f"flightmix: warning: {w}", file=sys.stderr)
    if not result.flew:
        print(f"flightmix: sim: {result.verdict}: {result.reason}", file=sys.stderr)
    return EXIT_FLEW if result.flew else EXIT_CRASHED


def _monte_carlo(
    args: argparse.Namespace, params: Any, airframe: Any, scenario: Any, names: dict[str, Any]
) -> int:
    from flightmix.cli._common import dumps_json
    from flightmix.sim import monte_carlo

    show = sys.stderr.isatty() and not args.json

    def progress(done: int, total: int) -> None:
        print(f"\rflightmix: sim: {done} of {total} flights", end="", file=sys.stderr, flush=True)

    mc = monte_carlo(
        params,
        airframe,
        scenario,
        args.monte_carlo,
        seed=args.seed,
        engine=args.engine,
        rate_hz=args.rate_hz,
        substeps=args.substeps,
        allocator=args.allocator,
        progress=progress if show else None,
    )
    if show:
        print(file=sys.stderr)
    counts: dict[str, int] = {}
    for o in mc.outcomes:
        counts[o.verdict] = counts.get(o.verdict, 0) + 1
    worst = mc.worst()
    if args.json:
        print(dumps_json({
            **names, "checked": not args.no_check, "n": mc.n, "flown": mc.flown,
            "seed": mc.seed, "verdicts": counts,
            "worst": [{**c.to_json(), "variant": i} for c, i in worst],
            "failures": [
                {"variant": o.index, "verdict": o.verdict, "reason": o.reason}
                for o in mc.failures
            ],
        }))  # fmt: skip
    else:
        unchecked = "" if not args.no_check else ", flown UNCHECKED (--no-check)"
        rows = [
            f"{scenario.name} ({airframe.name}), Monte-Carlo of {mc.n} variants, seed {mc.seed}"
            f"{unchecked}: {mc.flown} of {mc.n} flew"
            + "".join(f", {v} {k}" for k, v in counts.items() if k != "flew")
        ]
        rows.append("  worst over the variants:")
        rows.extend(f"  {_criterion_row(c)}  (variant {i})" for c, i in worst)
        if mc.failures:
            rows.append("  failures (fly one again with --variant I):")
            rows.extend(
                f"    variant {o.index}: {o.verdict}: {o.reason}" for o in mc.failures[:20]
            )
            if len(mc.failures) > 20:
                rows.append(f"    ... and {len(mc.failures) - 20} more (--json lists them all)")
        print("\n".join(rows))
    if mc.failures:
        first = mc.failures[0]
        print(
            f"flightmix: sim: {len(mc.failures)} of {mc.n} variants did not fly (first: variant "
            f"{first.index}, {first.verdict}: {first.reason}); fly one with --seed {mc.seed} "
            f"--variant I",
            file=sys.stderr,
        )
        return EXIT_CRASHED
    return EXIT_FLEW


def _criterion_row(c: Any) -> str:
    from flightmix.sim import format_number

    value = "never" if c.value is None else f"{format_number(c.value)} {c.unit}".strip()
    sign = ">=" if c.at_least else "<="
    limit = f"{sign} {format_number(c.limit)} {c.unit}".strip()
    mark = "pass" if c.passed else "FAIL"
    if not c.judged:
        mark = "reported"
    return f"{c.name:<58} {value:>14}  {limit:<16} {mark}"


def render_text(result: Any, airframe_name: str) -> str:
    """The human report: verdict with its reason, the criteria, metrics, final state."""
    m = result.metrics
    unchecked = "" if result.checked else " (flown UNCHECKED: --no-check)"
    head = (
        f"{result.scenario} ({airframe_name}, {result.t_end_s:.2f} s at {result.rate_hz:g} Hz, "
        f"allocator {result.allocator}){unchecked}: "
        f"{result.verdict.upper()}"
    )
    if result.reason:
        head += f": {result.reason}"
    rows = [head]
    if result.criteria:
        rows.append(f"  {'criterion':<58} {'value':>14}  {'limit':<16} result")
        rows.extend(f"  {_criterion_row(c)}" for c in result.criteria)
    rows.append("  metrics:")

    def deg(x: float | None) -> str:
        return "-" if x is None else f"{math.degrees(x):.2f} deg"

    rows.append(f"  {'max tilt':<22}{deg(m['max_tilt_rad'])}")
    rows.append(
        f"  {'attitude error':<22}rms {deg(m['attitude_error_rms_rad'])}, "
        f"max {deg(m['attitude_error_max_rad'])}"
    )
    for s in m["steps"]:
        unit = "rad/s" if s["signal"] == "yaw_rate" else "rad"
        rise = "-" if s["rise_time_s"] is None else f"{s['rise_time_s']:.3f} s"
        over = "-" if s["overshoot"] is None else f"{100 * s['overshoot']:.1f} %"
        final = "-" if s["final"] is None else f"{s['final']:.4g} {unit}"
        rows.append(
            f"  {s['signal'] + ' step':<22}{s['target']:+g} {unit} at {s['t_s']:g} s: "
            f"rise {rise}, overshoot {over}, final {final}"
        )
    rows.append(f"  {'motor saturated':<22}{100 * m['saturation_fraction']:.1f} % of armed time")
    if m["motor_min"] is not None:
        rows.append(f"  {'motor outputs':<22}" + "  ".join(
            f"{label} (out {o}) {lo:.3f}..{hi:.3f}"
            for label, o, lo, hi in zip(
                result.rotor_labels, result.motor_outputs, m["motor_min"], m["motor_max"],
                strict=True,
            )
        ))  # fmt: skip
    hover = m["hover_throttle"]
    rows.append(f"  {'hover throttle':<22}{'-' if hover is None else f'{hover:.3f} (0..1)'}")
    f = result.final

    def vec(values: Any, digits: int, scale: float = 1.0) -> str:
        return ", ".join(_no_minus_zero(f"{scale * v:.{digits}f}") for v in values)

    rows.append(
        f"  {'final':<22}position NED [{vec(f['position_m'], 2)}] m, "
        f"velocity [{vec(f['velocity_m_s'], 2)}] m/s, "
        f"roll/pitch/yaw [{vec(f['euler_rad'], 1, 180.0 / math.pi)}] deg"
    )
    return "\n".join(rows)


def _no_minus_zero(text: str) -> str:
    """``-0.00`` -> ``0.00`` (a rounded tiny negative)."""
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text
