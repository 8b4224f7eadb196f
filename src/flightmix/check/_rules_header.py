"""Rules about the mixer header on the chosen board: PWM rates, timer groups, output types and
matrix columns of outputs the mixer does not drive."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.check._context import Context
from flightmix.check._findings import Finding, compact_names, compact_numbers, make
from flightmix.firmware import CUSTOM_MIXER_ID, PWM_MAX_HZ, OutputType, rate_kind
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

#: Highest rate (Hz) a servo is driven at: digital servos accept up to about 333 Hz.
SERVO_MAX_HZ = 330.0
#: Motors at or below this rate (Hz) respond slowly (standard ESC PWM is 490 Hz).
MOTOR_SLOW_HZ = 50.0


def _outputs(items: Sequence[int]) -> str:
    return ("output " if len(items) == 1 else "outputs ") + compact_numbers(items)


def _kinds(ctx: Context, items: Sequence[int]) -> str:
    labels = sorted({ctx.types[i].label for i in items})
    return " and ".join(labels)


def _hz(rate: float) -> str:
    return f"{rate:g} Hz"


def pwm_rates(ctx: Context) -> Iterator[Finding]:
    """``pwm-rate-zero``, ``pwm-rate-zero-aux``, ``pwm-rate-invalid``."""
    if ctx.mixer is None:
        return
    board = ctx.board
    lines = ctx.lines
    rates = ctx.rates
    n = min(board.n_outputs, N_MIXER_OUTPUTS)
    driven = {OutputType.MOTOR, OutputType.SERVO}
    zero_aux: list[int] = []
    for i in range(n):
        rate = rates[i]
        name = pwm_rate_param(i)
        kind = ctx.types[i]
        if rate_kind(rate) == "invalid":
            yield make(
                "pwm-rate-invalid",
                f"{name} = {rate:g} on {kind.label} output {i} is neither standard PWM "
                f"(0..{PWM_MAX_HZ:g} Hz) nor DShot (150000..1200000 Hz)",
                "use 490 for ESCs (or a DShot rate such as 600000), 50 for servos",
                [name],
                lines=lines,
            )
            continue
        if rate != 0.0:
            continue
        if kind in driven:
            yield make(
                "pwm-rate-zero",
                f"{name} = 0 on {kind.label} output {i}: the STM32 driver divides by zero",
                f"set {name} = {'490' if kind == OutputType.MOTOR else '50'}",
                [name],
                lines=lines,
            )
            continue
        group = board.group_of(i)
        victims = [j for j in group if j != i and ctx.types[j] in driven]
        if board.rate_setter(i) == i and victims:
            yield make(
                "pwm-rate-zero",
                f"{name} = 0 on {kind.label} output {i}, which sets the rate of timer group "
                f"{board.group_label(group)} ({_outputs(victims)} driven): the STM32 driver "
                "divides by zero",
                f"set {name} to the rate of {_outputs(victims)}",
                [name],
                lines=lines,
            )
            continue
        zero_aux.append(i)
    if zero_aux:
        names = [pwm_rate_param(i) for i in zero_aux]
        yield make(
            "pwm-rate-zero-aux",
            f"{_kinds(ctx, zero_aux)} {_outputs(zero_aux)} at 0 Hz "
            f"(the default of a custom mixer): the STM32 driver divides by zero if it sets "
            f"{'it' if len(zero_aux) == 1 else 'them'} up or an aux command drives "
            f"{'it' if len(zero_aux) == 1 else 'them'}",
            f"set {compact_names(names)} to 50 (or the rate of their timer group)",
            names,
            lines=lines,
        )


#: What a harmful timer-group rate does to one kind of output: (asked, verb, got, why).
_Harm = tuple[str, str, str, str]


def _harm(ctx: Context, i: int, asked: float, win: float) -> _Harm | None:
    """What the winning rate ``win`` of its timer group does to output ``i`` (which asked for
    ``asked``) when it changes what the hardware does, as (the rate it asks for, ``run at`` or
    ``get``, what it gets, why that matters); None when it is harmless."""
    kind = ctx.types[i]
    if win == 0.0 or "invalid" in (rate_kind(asked), rate_kind(win)):
        return None  # pwm-rate-zero / pwm-rate-invalid report these
    if kind == OutputType.MOTOR:
        if rate_kind(asked) != rate_kind(win):
            why = "an ESC set up for one does not understand the other"
            return _protocol(asked), "get", _protocol(win), why
        if ctx.multirotor and win <= MOTOR_SLOW_HZ < asked:
            why = "too slow for a multirotor's attitude control"
            return _hz(asked), "run at", _hz(win), why
    if kind == OutputType.SERVO and win > SERVO_MAX_HZ >= asked:
        if rate_kind(win) == "dshot":
            return _hz(asked), "get", f"DShot ({_hz(win)})", "servos do not understand DShot"
        return _hz(asked), "run at", _hz(win), "servos overheat or jitter above 330 Hz"
    return None


def _said(label: str, outs: Sequence[int], harm: _Harm) -> str:
    """``motor outputs 0-2 ask for 490 Hz but run at 50 Hz: too slow ...``."""
    asked, verb, got, why = harm
    one = len(outs) == 1
    verb = verb.replace("run", "runs").replace("get", "gets") if one else verb
    return f"{label} {_outputs(outs)} ask{'s' if one else ''} for {asked} but {verb} {got}: {why}"


def _protocol(rate: float) -> str:
    return f"DShot ({_hz(rate)})" if rate_kind(rate) == "dshot" else f"PWM at {_hz(rate)}"


def timer_groups(ctx: Context) -> Iterator[Finding]:
    """``pwm-group-harmful``, ``pwm-group-conflict``, ``motor-rate-low``, ``servo-rate-high``."""
    if ctx.mixer is None:
        return
    reported: set[int] = set()  # outputs a harmful conflict already covers
    for group in ctx.board.timer_groups:
        finding = _group_conflict(ctx, group)
        if finding is None:
            continue
        if finding.rule == "pwm-group-harmful":
            reported.update(group)
        yield finding
    yield from _rate_findings(ctx, reported)


def _group_conflict(ctx: Context, group: Sequence[int]) -> Finding | None:
    """``pwm-group-harmful`` or ``pwm-group-conflict``: the outputs of one timer group ask for
    different rates (the one written last sets the group's), or ``None``."""
    board, rates = ctx.board, ctx.rates
    requested = {rates[i] for i in group}
    if len(requested) < 2:
        return None
    setter = max(group)
    win = rates[setter]
    losers = [i for i in group if rates[i] != win]
    asked = ", ".join(f"{i} ({ctx.types[i].label}) {_hz(rates[i])}" for i in losers)
    conflict = (
        f"timer group {board.group_label(group)} of the {board.label} asks for "
        f"{', '.join(_hz(r) for r in sorted(requested))}: output {setter} is written last, so "
        f"the whole group runs at {_hz(win)}"
    )
    harms: dict[tuple[str, _Harm], list[int]] = {}
    for i in losers:
        harm = _harm(ctx, i, rates[i], win)
        if harm is not None:
            harms.setdefault((ctx.types[i].label, harm), []).append(i)
    if harms:
        return _harmful_group(ctx, group, setter, conflict, harms)
    return make(
        "pwm-group-conflict",
        f"{conflict} (output {asked})",
        f"give {compact_names(pwm_rate_param(i) for i in group)} one rate",
        [pwm_rate_param(i) for i in (setter, *losers)],
        lines=ctx.lines,
    )


def _harmful_group(
    ctx: Context,
    group: Sequence[int],
    setter: int,
    conflict: str,
    harms: dict[tuple[str, _Harm], list[int]],
) -> Finding:
    """``pwm-group-harmful``: the group's rate harms some of its actuators (``harms``: by kind
    and harm, the outputs hurt); the fix is one rate for the group, or moving actuators."""
    board, rates = ctx.board, ctx.rates
    hurt = sorted(i for outs in harms.values() for i in outs)
    said = "; ".join(_said(label, outs, harm) for (label, harm), outs in harms.items())
    wanted = sorted({rates[i] for i in hurt})
    # Would the rate the hurt outputs ask for harm another output of the group? Then
    # one shared rate cannot work (a motor and a servo): only moving actuators does.
    shared_breaks = len(wanted) > 1 or any(
        _harm(ctx, j, rates[j], wanted[0]) is not None
        for j in group
        if j not in hurt and ctx.types[j] != OutputType.AUX
    )
    move = (
        f"move the actuators on {_outputs(hurt)} to a timer group of their own (or "
        f"move the others off {board.group_label(group)}), so that each timer group "
        "drives one kind at one rate: no one rate for the whole group works for all of them"
        if shared_breaks
        else f"give {compact_names(pwm_rate_param(i) for i in group)} the rate of "
        f"{_outputs(hurt)} ({_hz(wanted[0])}), or move the actuators so that each "
        "timer group drives one kind at one rate"
    )
    return make(
        "pwm-group-harmful",
        f"{conflict}: {said}",
        move,
        [*(pwm_rate_param(i) for i in hurt), pwm_rate_param(setter)],
        lines=ctx.lines,
    )


def _rate_findings(ctx: Context, reported: set[int]) -> Iterator[Finding]:
    """``motor-rate-low``, ``servo-rate-high``: the rates the outputs really run at (outputs a
    harmful group conflict covers, ``reported``, are left out)."""
    lines = ctx.lines
    effective = ctx.board.effective_rates(list(ctx.rates))
    slow = [
        i
        for i in ctx.motors
        if 0.0 < effective[i] <= MOTOR_SLOW_HZ
        and rate_kind(effective[i]) == "pwm"
        and i not in reported
    ]
    if slow and ctx.multirotor:
        names = [pwm_rate_param(i) for i in slow]
        yield make(
            "motor-rate-low",
            f"motor {_outputs(slow)} run at {_hz(effective[slow[0]])}: the ESCs get a new "
            "command only every 20 ms, too slow for a multirotor's attitude control",
            f"set {compact_names(names)} (and the rest of their timer groups) to 490",
            names,
            lines=lines,
        )
    fast = [i for i in ctx.servos if effective[i] > SERVO_MAX_HZ and i not in reported]
    if fast:
        names = [pwm_rate_param(i) for i in fast]
        yield make(
            "servo-rate-high",
            f"servo {_outputs(fast)} run at {_hz(effective[fast[0]])}: servos take 50 Hz (digital "
            f"ones up to about 333 Hz) and overheat or jitter above",
            f"set {compact_names(names)} to 50 and keep servos and motors in separate timer groups",
            names,
            lines=lines,
        )


def matrix_columns(ctx: Context) -> Iterator[Finding]:
    """``matrix-aux-column``, ``output-not-on-board``, ``matrix-passthrough-motor``."""
    if ctx.mixer is None:
        return
    lines = ctx.lines
    board = ctx.board
    matrices: list[tuple[Literal["PRI", "SEC"], NDArray[np.float64]]] = []
    if ctx.primary_is_custom:
        matrices.append(("PRI", ctx.primary))
    if ctx.secondary_id == CUSTOM_MIXER_ID and ctx.secondary is not None:
        matrices.append(("SEC", ctx.secondary))
    ignored = {OutputType.AUX, OutputType.GPIO}
    for prefix, m in matrices:
        aux_cols = [
            b for b in range(min(board.n_outputs, N_MIXER_OUTPUTS))
            if ctx.types[b] in ignored and np.any(m[:, b] != 0)
        ]  # fmt: skip
        if aux_cols:
            names = [
                mixer_param(prefix, a, b) for b in aux_cols for a in range(N_INPUTS) if m[a, b] != 0
            ]
            yield make(
                "matrix-aux-column",
                f"{prefix}_MIXER has gains in the {_columns(aux_cols)} of "
                f"{_kinds(ctx, aux_cols)} {_outputs(aux_cols)}: the mixer ignores them (those "
                "outputs take aux commands)",
                f"set {compact_names(output_type_param(b) for b in aux_cols)} to 2 (motor) or 1 "
                "(servo) if something is connected, else zero the column",
                [*(output_type_param(b) for b in aux_cols), *names],
                lines=lines,
            )
    if ctx.primary_id == 0:
        return  # ESC calibration drives ten outputs whatever the board has
    missing: list[int] = []
    off_board: list[str] = []
    for b in range(board.n_outputs, N_MIXER_OUTPUTS):
        nonzero = [
            mixer_param(prefix, a, b)
            for prefix, m in matrices
            for a in range(N_INPUTS)
            if m[a, b] != 0
        ]
        if ctx.types[b] in (OutputType.MOTOR, OutputType.SERVO) or nonzero:
            missing.append(b)
            off_board.extend([output_type_param(b), *nonzero])
    if missing:
        what = ", ".join(f"{ctx.types[b].label} output {b}" for b in missing)
        yield make(
            "output-not-on-board",
            f"the mixer drives {what}, but the {board.label} has outputs 0..{board.n_outputs - 1} "
            "only: whatever the mixer sends there never reaches an actuator",
            f"move those actuators to outputs below {board.n_outputs} (or check --board)",
            off_board,
            lines=lines,
        )
    if ctx.primary_is_custom:
        feeds = [(a, b) for a in range(6, N_INPUTS) for b in ctx.motors if ctx.primary[a, b] != 0]
        if feeds:
            rows = sorted({a for a, _ in feeds})
            yield make(
                "matrix-passthrough-motor",
                f"pass-through input{'s' if len(rows) > 1 else ''} "
                f"{', '.join(f'u{a}' for a in rows)} (rows 6..9, always from the primary) "
                f"{'feeds' if len(rows) == 1 else 'feed'} "
                f"motor {_outputs(sorted({b for _, b in feeds}))}: offboard pass-through commands "
                "move the motors",
                "zero rows 6..9 in the motor columns unless that is intended",
                [mixer_param("PRI", a, b) for a, b in feeds],
                lines=lines,
            )


def _columns(cols: Sequence[int]) -> str:
    return "column" if len(cols) == 1 else "columns"
