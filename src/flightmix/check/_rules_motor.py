"""Rules about the motor model, hover and arming: motor and propeller parameters that are not
physical, NUM_MOTORS, hover throttle, FAILSAFE_THR and MOTOR_IDLE_THR."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from flightmix.check._context import Context, rotor_thrusts
from flightmix.check._findings import Finding, make
from flightmix.model import GRAVITY, INCH_M, MIN_MOTOR_KV
from flightmix.params import N_MIXER_OUTPUTS

#: A back-EMF constant above this (V s/rad) is a motor rated in rpm/V (>= 1 rpm/V is 9.5 V s/rad
#: only for absurd motors; real ones are 0.002..0.1 V s/rad).
KV_RPM_PER_V_ABOVE = 1.0
#: A propeller diameter above this (m) is a diameter in inches (or millimetres above 40).
DIAMETER_INCHES_ABOVE = 2.0
#: Hover throttle above this leaves no margin to manoeuvre.
HOVER_THROTTLE_LIMIT = 0.8
#: A failsafe throttle command below this fraction of the hover command is "far below hover":
#: on RC loss the vehicle falls instead of sinking.
FAILSAFE_BELOW_HOVER = 0.5


def motor_constants(ctx: Context) -> Iterator[Finding]:
    """``motor-kv-units``, ``prop-diameter-units``, ``motor-resistance``, ``motor-constants``
    (only with USE_MOTOR_PARAM = 1: otherwise the firmware does not use them)."""
    if not ctx.use_motor_param:
        return
    lines = ctx.lines
    kv = ctx.value("MOTOR_KV")
    if kv > KV_RPM_PER_V_ABOVE:
        yield make(
            "motor-kv-units",
            f"MOTOR_KV = {kv:g} looks like rpm/V, but the firmware wants the back-EMF constant "
            "in V s/rad: the motor model is off by a factor of thousands",
            f"set MOTOR_KV = {60.0 / (2.0 * math.pi * kv):.5g} (60 / (2 pi x {kv:g}))",
            ["MOTOR_KV"],
            lines=lines,
        )
    elif kv < MIN_MOTOR_KV:
        yield make(
            "motor-constants",
            f"MOTOR_KV = {kv:g}: below 1e-7 the firmware logs an error and every motor output is 0",
            "set MOTOR_KV to the motor's back-EMF constant in V s/rad (60 / (2 pi x rpm/V))",
            ["MOTOR_KV"],
            lines=lines,
        )
    d = ctx.value("PROP_DIAMETER")
    if d > DIAMETER_INCHES_ABOVE:
        unit, metres = ("inches", d * INCH_M) if d <= 40 else ("millimetres", d / 1000.0)
        yield make(
            "prop-diameter-units",
            f"PROP_DIAMETER = {d:g} looks like {unit}, but the firmware wants metres: thrust "
            "and torque (D^4, D^5) are off by orders of magnitude",
            f"set PROP_DIAMETER = {metres:.4g}",
            ["PROP_DIAMETER"],
            lines=lines,
        )
    r = ctx.value("MOTOR_RESISTANCE")
    if r <= 0:
        yield make(
            "motor-resistance",
            f"MOTOR_RESISTANCE = {r:g} is not physical: the motor model loses its torque term",
            "set the winding resistance in ohms (from the motor's data sheet, typically 0.02..0.5)",
            ["MOTOR_RESISTANCE"],
            lines=lines,
        )
    for name, what in (
        ("PROP_CT", "a positive thrust coefficient"),
        ("PROP_CQ", "a positive torque coefficient"),
        ("PROP_DIAMETER", "a positive diameter in metres"),
        ("BATT_VOLT_MAX", "the full battery voltage"),
    ):
        value = ctx.value(name)
        if value <= 0:
            yield make(
                "motor-constants",
                f"{name} = {value:g} is not physical: the motor model needs {what}",
                f"set {name} to {what}",
                [name],
                lines=lines,
            )
    positive = all(ctx.value(n) > 0 for n in ("PROP_CT", "PROP_DIAMETER", "BATT_VOLT_MAX"))
    if positive and kv >= MIN_MOTOR_KV and r > 0 and ctx.t_max is None:
        yield make(
            "motor-constants",
            f"BATT_VOLT_MAX = {ctx.value('BATT_VOLT_MAX'):g} V, MOTOR_KV = {kv:g}, "
            f"PROP_DIAMETER = {d:g} m: the maximum thrust they give does not fit in the "
            "firmware's float32 (every thrust command overflows)",
            "set BATT_VOLT_MAX to the full battery voltage and the motor and propeller constants "
            "to their data-sheet values",
            ["BATT_VOLT_MAX", "MOTOR_KV", "PROP_DIAMETER", "PROP_CT"],
            lines=lines,
        )
    i0 = ctx.value("NO_LOAD_CURRENT")
    if i0 < 0:
        yield make(
            "motor-constants",
            f"NO_LOAD_CURRENT = {i0:g} A is not physical",
            "set the motor's no-load current in amperes (0 if unknown)",
            ["NO_LOAD_CURRENT"],
            lines=lines,
        )


def num_motors(ctx: Context) -> Iterator[Finding]:
    """``num-motors``: T_max (newtons per unit throttle) is computed with NUM_MOTORS. Only for a
    custom primary: a canned one never loads the motor constants (``motor-param-canned``)."""
    if ctx.mixer is None or not ctx.use_motor_param or not ctx.motors:
        return
    if not ctx.primary_is_custom:
        return
    n = ctx.params.int_value("NUM_MOTORS")
    if n != len(ctx.motors):
        yield make(
            "num-motors",
            f"NUM_MOTORS = {n} but the mixer drives {len(ctx.motors)} "
            f"motor{'s' if len(ctx.motors) != 1 else ''}: with "
            "USE_MOTOR_PARAM = 1 the firmware scales throttle to newtons by NUM_MOTORS, so full "
            f"stick asks for {n}/{len(ctx.motors)} of the thrust the motors have",
            f"set NUM_MOTORS = {len(ctx.motors)}",
            ["NUM_MOTORS"],
            lines=ctx.lines,
        )


def hover_throttle(ctx: Context) -> Iterator[Finding]:
    """``hover-impossible``, ``hover-throttle-high`` (need the airframe's mass)."""
    hover = ctx.hover
    air = ctx.airframe
    if hover is None or hover.basis != "mass" or air is None or air.airframe is None:
        return
    model = air.airframe
    weight = model.mass_kg * GRAVITY
    lines = ctx.lines
    battery = ctx.value("BATT_VOLT_MAX")
    if not hover.reachable:
        if ctx.physical:
            msg = (
                f"to hover the {model.mass_kg:g} kg airframe ({weight:.3g} N) the motors would "
                f"need output {hover.max_output:.3g} at BATT_VOLT_MAX = {battery:g} V: more than "
                "full throttle, so the vehicle cannot take off"
            )
        else:
            assert ctx.probe is not None
            u = np.zeros(10)
            u[ctx.throttle_axis] = ctx.throttle_sign
            out = ctx.probe.mix(u, override="both", armed=True)
            full = rotor_thrusts(
                model, out.raw[:N_MIXER_OUTPUTS].astype(np.float64), model.battery_max_v
            )
            msg = (
                f"at full throttle the airframe's motors lift {full:.3g} N at "
                f"{model.battery_max_v:g} V, less than the {weight:.3g} N the {model.mass_kg:g} kg "
                "airframe weighs: the vehicle cannot take off"
            )
        yield make(
            "hover-impossible",
            msg,
            "use bigger motors or propellers, a higher battery voltage or less mass (and check the "
            "motor and propeller parameters)",
            ["BATT_VOLT_MAX", "MOTOR_KV", "PROP_DIAMETER", "PROP_CT"],
            lines=lines,
        )
        return
    throttle = max(float(hover.outputs[m]) for m in ctx.motors)
    if throttle > HOVER_THROTTLE_LIMIT:
        yield make(
            "hover-throttle-high",
            f"the {model.mass_kg:g} kg airframe hovers at throttle {throttle:.2f} at full battery "
            f"(above {HOVER_THROTTLE_LIMIT:g}): no margin to climb or manoeuvre, none at all as "
            "the battery drains",
            "use bigger motors or propellers, a higher battery voltage or less mass",
            ["BATT_VOLT_MAX", "MOTOR_KV", "PROP_DIAMETER"],
            lines=lines,
        )


def failsafe(ctx: Context) -> Iterator[Finding]:
    """``failsafe-throttle`` (the file sets FAILSAFE_THR outside 0..1) and
    ``failsafe-throttle-unset`` (the file does not set it: param_load_from_file keeps the
    board's own value, which may or may not be in 0..1)."""
    if ctx.fixed_wing_flag:
        return
    if "FAILSAFE_THR" not in ctx.params:  # not in the file, or an entry the board skips
        default = ctx.value("FAILSAFE_THR")
        yield make(
            "failsafe-throttle-unset",
            "the file does not set FAILSAFE_THR: loading it keeps the board's own value, and "
            "with FIXED_WING = 0 (the multirotor path) the board refuses to arm unless that is "
            f"in 0..1 (the firmware default is {default:g})",
            "add FAILSAFE_THR to the file (the throttle for an RC loss, a little below hover), "
            "or check the board's value",
            ["FAILSAFE_THR"],
            lines=ctx.lines,
        )
        return
    value = ctx.value("FAILSAFE_THR")
    if 0.0 <= value <= 1.0:
        return
    yield make(
        "failsafe-throttle",
        f"FAILSAFE_THR = {value:g} with FIXED_WING = 0 (the multirotor path): the board "
        "refuses to arm until it is set in 0..1",
        "set FAILSAFE_THR to the throttle for an RC loss, a little below hover",
        ["FAILSAFE_THR"],
        lines=ctx.lines,
    )


def failsafe_low(ctx: Context) -> Iterator[Finding]:
    """``failsafe-throttle-low``: on RC loss the board commands FAILSAFE_THR as RC throttle
    (times RC_MAX_THR, and times NUM_MOTORS x T_max newtons with USE_MOTOR_PARAM = 1), and a
    command below :data:`FAILSAFE_BELOW_HOVER` of the hover command drops the vehicle. Needs the
    airframe's mass (the hover point)."""
    hover = ctx.hover
    air = ctx.airframe
    if ctx.fixed_wing_flag or "FAILSAFE_THR" not in ctx.params or ctx.probe is None:
        return
    if hover is None or hover.basis != "mass" or not hover.reachable or air is None:
        return
    model = air.airframe
    value = ctx.value("FAILSAFE_THR")
    rc_max = ctx.value("RC_MAX_THR")
    if model is None or not 0.0 <= value <= 1.0 or not rc_max > 0:
        return
    if ctx.use_motor_param and not ctx.physical:
        return  # a canned primary with motor parameters: motor-param-canned says it
    scale = rc_max
    if ctx.physical:
        if ctx.t_max is None:
            return
        scale *= ctx.t_max
    command, stick = value * scale, hover.level / scale
    if command >= FAILSAFE_BELOW_HOVER * hover.level:
        return
    weight = model.mass_kg * GRAVITY
    if ctx.physical:
        lift = command
    else:
        u = np.zeros(10)
        u[ctx.throttle_axis] = ctx.throttle_sign * command
        out = ctx.probe.mix(u, override="both", armed=True)
        raw = out.raw[:N_MIXER_OUTPUTS].astype(np.float64)
        lift = rotor_thrusts(model, raw, model.battery_max_v)
    fraction = max(0.0, lift / weight)
    if ctx.physical:
        units = f"x RC_MAX_THR {rc_max:g} x NUM_MOTORS x T_max {ctx.t_max:.4g} N = {command:.3g} N"
    else:
        units = f"x RC_MAX_THR {rc_max:g} = throttle {command:.3g}"
    yield make(
        "failsafe-throttle-low",
        f"FAILSAFE_THR = {value:g} is far below the hover throttle {stick:.2f} of the "
        f"{model.mass_kg:g} kg airframe (at full battery): on RC loss the board commands "
        f"{value:g} {units}, which lifts {100 * fraction:.0f} % of its {weight:.3g} N weight, "
        f"so it falls (at first {GRAVITY * (1 - min(fraction, 1.0)):.2g} m/s^2) instead of "
        "sinking slowly",
        f"set FAILSAFE_THR a little below the hover throttle, e.g. {0.9 * stick:.2f}",
        ["FAILSAFE_THR", "RC_MAX_THR"],
        lines=ctx.lines,
    )


def idle_throttle(ctx: Context) -> Iterator[Finding]:
    """``idle-above-hover``: the idle floor lifts the vehicle, or the yaw cut covers hover."""
    hover = ctx.hover
    if hover is None or not ctx.motors:
        return
    idle = ctx.value("MOTOR_IDLE_THR")
    spin = ctx.params.int_value("ARM_SPIN_MOTORS") != 0
    lifting = [m for m in ctx.motors if hover.dot[m] > 0]
    if not lifting:
        return
    lowest = min(float(hover.outputs[m]) for m in lifting)
    problems = []
    if spin and idle >= lowest and idle > 0:
        problems.append(
            f"armed, the motors idle at {idle:g}, at or above the hover throttle ({lowest:.3g} "
            f"at {hover.describe(ctx.physical)}): the vehicle lifts off on arming or cannot descend"
        )
    command = abs(float(hover.u[ctx.throttle_axis]))
    if command < idle:
        problems.append(
            f"the firmware zeroes yaw while |u[RC_F_AXIS]| < MOTOR_IDLE_THR, and at "
            f"{hover.describe(ctx.physical)} |u[RC_F_AXIS]| = {command:.3g}: no yaw control in "
            "the hover"
        )
    if problems:
        yield make(
            "idle-above-hover",
            f"MOTOR_IDLE_THR = {idle:g}: " + "; ".join(problems),
            "set MOTOR_IDLE_THR to the lowest throttle that keeps the motors turning (about "
            "0.05..0.15), well below hover",
            ["MOTOR_IDLE_THR", "ARM_SPIN_MOTORS"],
            lines=ctx.lines,
        )
