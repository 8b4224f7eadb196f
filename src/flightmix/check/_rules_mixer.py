"""Rules about the mixer selection: PRIMARY_MIXER, SECONDARY_MIXER, USE_MOTOR_PARAM, FIXED_WING
and the RC throttle axis."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.check._context import Context, input_label
from flightmix.check._findings import Finding, make
from flightmix.firmware import (
    CANNED_NAMES,
    CUSTOM_MIXER_ID,
    FIXED_WING_IDS,
    NO_SECONDARY_ID,
    canned_mixer,
)
from flightmix.model import RotorModel
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

Scale = Literal["throttle", "omega2"]
_CANNED_IDS = f"0..{len(CANNED_NAMES) - 1}"


def primary_selection(ctx: Context) -> Iterator[Finding]:
    """``primary-missing``, ``primary-invalid``."""
    lines = ctx.lines
    if "PRIMARY_MIXER" not in ctx.present:
        what = (
            "the PRIMARY_MIXER entry is skipped by rosflight_io (see its finding)"
            if "PRIMARY_MIXER" in ctx.skipped
            else "PRIMARY_MIXER is not in the file"
        )
        yield make(
            "primary-missing",
            f"{what}: a board at its defaults holds 255, mixing is disabled and it cannot arm",
            "add PRIMARY_MIXER: a canned id "
            f"{_CANNED_IDS} or 11 (custom, with PRI_MIXER_a_b and the header)",
            ["PRIMARY_MIXER"],
        )
    elif ctx.mixer is None:
        yield make(
            "primary-invalid",
            f"PRIMARY_MIXER = {ctx.primary_id} is not a mixer (valid: 0..11): mixing is disabled, "
            "every output stays at 1000 us and the board cannot arm",
            f"set PRIMARY_MIXER to a canned id {_CANNED_IDS} or 11 (custom)",
            ["PRIMARY_MIXER"],
            lines=lines,
        )


def primary_empty(ctx: Context) -> Iterator[Finding]:
    """``primary-empty``: a custom primary (a fresh one: every header and matrix value 0)."""
    if ctx.mixer is None or not ctx.primary_is_custom:
        return
    driven = ctx.motors + ctx.servos
    header = [output_type_param(i) for i in range(N_MIXER_OUTPUTS)]
    if not driven:
        yield make(
            "primary-empty",
            "PRIMARY_MIXER = 11 (custom), but no output of the board is a motor or servo "
            "(every PRI_MIXER_OUT_i is 0 AUX or 3 GPIO): the board arms and nothing moves",
            "set PRI_MIXER_OUT_i = 2 for each motor output (1 for servos) and load the matrix",
            ["PRIMARY_MIXER", *header],
            lines=ctx.lines,
        )
    elif not np.any(ctx.primary[:6][:, driven] != 0):
        yield make(
            "primary-empty",
            "PRIMARY_MIXER = 11 (custom), but its matrix is zero for every motor and servo "
            "(rows Fx..Qz): no command moves anything",
            "load the mixing matrix (PRI_MIXER_a_b), e.g. from flightmix.design.design_mixer",
            ["PRIMARY_MIXER"],
            lines=ctx.lines,
        )


def secondary_selection(ctx: Context) -> Iterator[Finding]:
    """``secondary-invalid``, ``secondary-vtail-inverted``, ``secondary-fixedwing-inverted``."""
    if ctx.mixer is None:
        return
    lines = ctx.lines
    sid = ctx.secondary_id
    if not ctx.secondary_valid:
        given = "SECONDARY_MIXER" in ctx.present
        if given and sid == NO_SECONDARY_ID:
            return  # the documented "no secondary" (what flightmix writes): nothing to report
        yield make(
            "secondary-invalid",
            f"SECONDARY_MIXER = {sid}{'' if given else ' (the default)'} is not a mixer: "
            "offboard commands use a copy of the primary",
            "nothing to do if that is intended; else set SECONDARY_MIXER to 0..11",
            ["SECONDARY_MIXER"],
            lines=lines,
        )
    elif sid in FIXED_WING_IDS:
        as_primary = canned_mixer(sid).matrix
        as_secondary = canned_mixer(sid, as_secondary=True).matrix
        if np.allclose(as_primary, as_secondary, atol=1e-5):
            yield make(
                "secondary-fixedwing-inverted",
                f"SECONDARY_MIXER = {ctx.mixer_label(sid)}: the firmware pseudo-inverts a canned "
                "secondary, fixed-wing tables included; for this table the result equals the "
                "primary's",
                "nothing to do",
                ["SECONDARY_MIXER"],
                lines=lines,
            )
        else:
            a, b = np.unravel_index(
                int(np.argmax(np.abs(as_secondary - as_primary))), as_primary.shape
            )
            yield make(
                "secondary-vtail-inverted",
                f"SECONDARY_MIXER = {ctx.mixer_label(sid)} is pseudo-inverted by the firmware: "
                f"offboard {input_label(int(a))} reaches output {int(b)} with gain "
                f"{float(as_secondary[a, b]):+.3g} instead of {float(as_primary[a, b]):+.3g}, "
                "so offboard V-tail gains double",
                "halve the offboard controller's pitch and yaw gains, or use SECONDARY_MIXER = 11 "
                "with SEC_MIXER_a_b equal to the primary's table",
                ["SECONDARY_MIXER"],
                lines=lines,
            )


def esc_calibration(ctx: Context) -> Iterator[Finding]:
    """``esc-calibration-primary``."""
    if ctx.mixer is not None and ctx.primary_id == 0:
        yield make(
            "esc-calibration-primary",
            "PRIMARY_MIXER = 0 (ESC calibration) drives every output with +Fz while RC throttle "
            "arrives as -Fz: the outputs only reach 0 or idle, and the vehicle cannot fly",
            "set PRIMARY_MIXER back to the vehicle's mixer after calibrating the ESCs",
            ["PRIMARY_MIXER"],
            lines=ctx.lines,
        )


def overwritten_values(ctx: Context) -> Iterator[Finding]:
    """``mixer-values-overwritten``: custom values in the file under a canned selection."""
    mixer = ctx.mixer
    if mixer is None or mixer.primary is None:
        return
    lines = ctx.lines
    checks: list[tuple[str, int, NDArray[np.float32], list[str]]] = []
    if ctx.primary_id != CUSTOM_MIXER_ID:
        differ = _differing(ctx, "PRI", mixer.primary.matrix)
        t = mixer.primary
        for i in range(N_MIXER_OUTPUTS):
            name = output_type_param(i)
            if name in ctx.present and int(ctx.params[name]) != int(t.output_types[i]):
                differ.append(name)
            name = pwm_rate_param(i)
            if name in ctx.present and float(ctx.params[name]) != float(t.pwm_rate_hz[i]):
                differ.append(name)
        checks.append(("PRIMARY_MIXER", ctx.primary_id, mixer.primary.matrix, differ))
    if ctx.secondary_valid and ctx.secondary_id != CUSTOM_MIXER_ID and mixer.secondary is not None:
        differ = _differing(ctx, "SEC", mixer.secondary.matrix)
        checks.append(("SECONDARY_MIXER", ctx.secondary_id, mixer.secondary.matrix, differ))
    for selector, mid, _matrix, differ in checks:
        if not differ:
            continue
        example = differ[0]
        yield make(
            "mixer-values-overwritten",
            f"{selector} = {ctx.mixer_label(mid)} is canned, but {len(differ)} "
            f"{'value' if len(differ) == 1 else 'values'} in the file "
            f"{'differs' if len(differ) == 1 else 'differ'} from it "
            f"(e.g. {example} = {ctx.params[example]:g}): the firmware overwrites them with the "
            "canned mixer",
            f"if you meant the custom values, set {selector} = 11; else drop them from the file",
            [selector, *differ],
            lines=lines,
        )


def _differing(
    ctx: Context, prefix: Literal["PRI", "SEC"], applied: NDArray[np.float32]
) -> list[str]:
    out = []
    for a in range(N_INPUTS):
        for b in range(N_MIXER_OUTPUTS):
            name = mixer_param(prefix, a, b)
            if name not in ctx.present:
                continue
            want = float(applied[a, b])
            if abs(float(ctx.params[name]) - want) > 1e-4 * max(1.0, abs(want)):
                out.append(name)
    return out


# -- motor parameters ---------------------------------------------------------------------------
def motor_param_canned(ctx: Context) -> Iterator[Finding]:
    """``motor-param-canned``."""
    if ctx.mixer is None or ctx.primary_is_custom or not ctx.use_motor_param:
        return
    yield make(
        "motor-param-canned",
        f"USE_MOTOR_PARAM = 1 with canned PRIMARY_MIXER = {ctx.mixer_label(ctx.primary_id)}: the "
        "firmware never loads the motor constants for a canned mixer and reads its throttle "
        "outputs as Omega^2, so the outputs are scaled wrongly",
        "set USE_MOTOR_PARAM = 0 (canned mixers assume it), or use a custom mixer designed with "
        "the motor parameters (PRIMARY_MIXER = 11)",
        ["USE_MOTOR_PARAM", "PRIMARY_MIXER"],
        lines=ctx.lines,
    )


def motor_param_unset(ctx: Context) -> Iterator[Finding]:
    """``motor-param-unset``: the file does not set USE_MOTOR_PARAM, so loading it keeps the
    board's own value, which a mixer in the other units turns into wrong outputs."""
    if ctx.mixer is None or "USE_MOTOR_PARAM" in ctx.params:
        return
    needed = 0
    if ctx.primary_is_custom:
        found = matrix_scale(ctx, ctx.primary)
        if found is not None and found[0] == "omega2":
            needed = 1
    units = "Omega^2 gains" if needed else "throttle fractions"
    yield make(
        "motor-param-unset",
        f"the file does not set USE_MOTOR_PARAM: loading it keeps the board's own value, and "
        f"this mixer (in {units}) needs USE_MOTOR_PARAM = {needed}",
        f"add USE_MOTOR_PARAM = {needed} to the file",
        ["USE_MOTOR_PARAM"],
        lines=ctx.lines,
    )


def thrust_gain(ctx: Context) -> float:
    """Thrust per Omega^2 (N s^2/rad^2) with the board's propeller parameters (firmware
    defaults where those are not physical)."""
    rotor = RotorModel.from_params(ctx.params)
    if not (rotor.ct > 0 and rotor.diameter_m > 0 and math.isfinite(rotor.ct * rotor.diameter_m)):
        rotor = RotorModel.from_params(ParamSet.empty())
    return rotor.thrust_gain


def matrix_scale(ctx: Context, matrix: NDArray[np.float64]) -> tuple[Scale, float, float] | None:
    """Whether ``matrix``'s motor gains have the size of throttle fractions or of Omega^2 gains.

    The typical gain is the median |Fz gain| of the motors (or of all their wrench gains when no
    motor has one). A mixer built with the motor model needs about ``1 / (n k_T)`` per newton
    (thousands, with k_T from PROP_CT and PROP_DIAMETER); a normalised mixer about 1. The
    threshold is their geometric mean. Returns (scale, typical gain, Omega^2 gain), or None.
    """
    motors = ctx.motors
    if not motors:
        return None
    fz = np.abs(matrix[2, motors])
    fz = fz[fz > 0]
    if fz.size == 0:
        fz = np.abs(matrix[:6][:, motors]).ravel()
        fz = fz[fz > 0]
        if fz.size == 0:
            return None
    typical = float(np.median(fz))
    omega2 = 1.0 / (len(motors) * thrust_gain(ctx))
    if omega2 <= 16.0:  # the two sizes are too close to tell apart
        return None
    scale: Scale = "omega2" if typical > math.sqrt(omega2) else "throttle"
    return scale, typical, omega2


def _half_throttle_peak(ctx: Context, override: int) -> float:
    """At half throttle: the largest raw motor output with USE_MOTOR_PARAM = 1, else the
    firmware's saturation divisor (largest |motor output| before scaling)."""
    assert ctx.probe is not None
    u = np.zeros(10)
    level = 0.5 * (ctx.t_max if ctx.use_motor_param and ctx.t_max else 1.0)
    u[ctx.throttle_axis] = ctx.throttle_sign * level
    out = ctx.probe.mix(u, override=override, armed=True)
    if ctx.use_motor_param:
        return max(float(out.raw[m]) for m in ctx.motors)
    return float(out.max_output)


def motor_param_scale(ctx: Context) -> Iterator[Finding]:
    """``motor-param-scale`` and ``motor-param-mixed``."""
    if ctx.mixer is None or not ctx.motors:
        return
    lines = ctx.lines
    candidates: list[tuple[str, Literal["PRI", "SEC"], NDArray[np.float64], int]] = []
    if ctx.primary_is_custom:
        candidates.append(("PRIMARY_MIXER", "PRI", ctx.primary, 0x3))
    sec_custom = ctx.secondary_valid and ctx.secondary_id == CUSTOM_MIXER_ID
    if sec_custom and ctx.secondary is not None:
        candidates.append(("SECONDARY_MIXER", "SEC", ctx.secondary, 0x0))
    for selector, prefix, matrix, override in candidates:
        found = matrix_scale(ctx, matrix)
        if found is None:
            continue
        scale, typical, omega2 = found
        names = [selector, "USE_MOTOR_PARAM"] + [mixer_param(prefix, 2, m) for m in ctx.motors]
        which = "custom primary" if prefix == "PRI" else "custom secondary"
        if ctx.use_motor_param and scale == "throttle":
            peak = _half_throttle_peak(ctx, override)
            yield make(
                "motor-param-scale",
                f"{which} with USE_MOTOR_PARAM = 1, but its Fz gains (typically {typical:.3g}) "
                f"have the size of throttle fractions, not of Omega^2 gains (about {omega2:.3g} "
                f"per N here): the motors barely turn (output {peak:.3g} at half throttle)",
                "set USE_MOTOR_PARAM = 0, or load a mixer designed with the motor parameters",
                names,
                lines=lines,
            )
        elif not ctx.use_motor_param and scale == "omega2":
            peak = _half_throttle_peak(ctx, override)
            yield make(
                "motor-param-scale",
                f"{which} with USE_MOTOR_PARAM = 0, but its Fz gains (typically {typical:.3g}) "
                "have the size of Omega^2 gains: at half throttle the motor outputs are "
                f"{peak:.3g} before scaling, so every motor saturates",
                "set USE_MOTOR_PARAM = 1 with the motor and propeller parameters, or load a "
                "normalised mixer",
                names,
                lines=lines,
            )
        if prefix == "SEC" and not ctx.primary_is_custom and scale == "omega2":
            yield make(
                "motor-param-mixed",
                f"canned PRIMARY_MIXER = {ctx.mixer_label(ctx.primary_id)} with a custom "
                "secondary designed with motor parameters: the user guide warns against it "
                "(both mixers should use motor parameters or neither; a canned mixer needs "
                "other controller gains)",
                "use a custom primary designed with the same motor parameters, or a normalised "
                "secondary",
                ["PRIMARY_MIXER", "SECONDARY_MIXER", "USE_MOTOR_PARAM"],
                lines=lines,
            )
    if (
        ctx.physical
        and ctx.secondary_valid
        and ctx.secondary_id != CUSTOM_MIXER_ID
        and ctx.secondary is not None
    ):
        yield make(
            "motor-param-scale",
            f"canned SECONDARY_MIXER = {ctx.mixer_label(ctx.secondary_id)} has throttle-sized "
            "gains, but USE_MOTOR_PARAM = 1 reads its outputs as Omega^2: offboard commands "
            "barely turn the motors",
            "use a custom secondary designed with the motor parameters (SECONDARY_MIXER = 11), "
            "or the primary (SECONDARY_MIXER = 255)",
            ["SECONDARY_MIXER", "USE_MOTOR_PARAM"],
            lines=lines,
        )


# -- fixed wing and the throttle axis -----------------------------------------------------------
def fixed_wing_flag(ctx: Context) -> Iterator[Finding]:
    """``fixed-wing-flag``."""
    if ctx.mixer is None or ctx.expected_fixed_wing is None:
        return
    if ctx.expected_fixed_wing == ctx.fixed_wing_flag:
        return
    if ctx.physical and ctx.expected_fixed_wing:
        return  # the motor model runs only on the multirotor path: FIXED_WING = 0 is the choice
    label = ctx.mixer_label(ctx.primary_id)
    if ctx.expected_fixed_wing:
        yield make(
            "fixed-wing-flag",
            f"FIXED_WING = 0 with fixed-wing mixer {label}: the board runs the multirotor path, "
            "so the rudder is cut at low throttle, REV_AILERON/ELEVATOR/RUDDER are ignored and "
            "FAILSAFE_THR must be set before it arms",
            "set FIXED_WING = 1",
            ["FIXED_WING", "PRIMARY_MIXER"],
            lines=ctx.lines,
        )
    else:
        yield make(
            "fixed-wing-flag",
            f"FIXED_WING = 1 with multirotor mixer {label}: no saturation scaling (a full roll "
            "at full throttle loses the roll), no yaw cut at idle, and REV_AILERON/ELEVATOR/"
            "RUDDER negate the torques",
            "set FIXED_WING = 0",
            ["FIXED_WING", "PRIMARY_MIXER"],
            lines=ctx.lines,
        )


def rc_throttle_axis(ctx: Context) -> Iterator[Finding]:
    """``rc-throttle-axis``: RC throttle must raise at least one motor output."""
    if ctx.mixer is None or ctx.primary_id == 0 or not ctx.motors:
        return
    p = ctx.primary
    motors = ctx.motors
    rc_axis = ctx.params.int_value("RC_F_AXIS")
    axis = ctx.throttle_axis

    def raises(row: int) -> bool:
        sign = -1.0 if row == 2 else 1.0
        return any(sign * p[row, m] > 0 for m in motors)

    if raises(axis):
        return
    good = [row for row in (0, 1, 2) if raises(row)]
    names = ["RC_F_AXIS"] + [mixer_param("PRI", axis, m) for m in motors]
    lands = f"u[{axis}] = {input_label(axis)}"
    if rc_axis != axis:
        lands += f" (RC_F_AXIS = {rc_axis} is not 0..2, so the firmware uses Fz)"
    if good:
        target = good[0]
        kind = "fixed-wing mixer" if ctx.kind == "fixed_wing" else "mixer"
        yield make(
            "rc-throttle-axis",
            f"RC throttle lands on {lands}, but {kind} {ctx.mixer_label(ctx.primary_id)} "
            f"takes throttle on {input_label(target)}: RC throttle never spins the motors up",
            f"set RC_F_AXIS = {target}",
            names,
            lines=ctx.lines,
        )
        return
    if any(p[axis, m] != 0 for m in motors):
        direction = "negative" if axis == 2 else "positive"
        yield make(
            "rc-throttle-axis",
            f"RC throttle arrives on {lands}{' as -throttle (NED: up is -z)' if axis == 2 else ''}"
            f", but the motors' gains on it have the wrong sign: more throttle gives less output",
            f"the motor gains of row {axis} (PRI_MIXER_{axis}_b) must be {direction}",
            names,
            lines=ctx.lines,
        )
