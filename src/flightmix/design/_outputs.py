"""The designed mixer on the board's outputs: the table, its PWM timer groups, its parameters.

:func:`board_table` lays the mixer (actuator x wrench input) out input x output on the
actuators' output channels with their output types and PWM rates, as the firmware holds it
(:class:`~flightmix.firmware.MixerTable`), and refuses a layout the board's PWM timer groups
would change (:func:`timer_group_moves`); :func:`mixer_params` writes it, with the motor model
and the flight mode, as the parameters to load; :func:`timer_group_warnings` says where the
timer groups of the known boards (:data:`TIMER_GROUPS`) would share one rate.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import DesignError
from flightmix.firmware import (
    BOARDS,
    CUSTOM_MIXER_ID,
    DEFAULT_FAILSAFE_THROTTLE,
    NO_SECONDARY_ID,
    Board,
    MixerTable,
    OutputType,
)
from flightmix.model import Airframe, RotorModel
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
    to_float32,
)

__all__ = [
    "TIMER_GROUPS",
    "board_table",
    "mixer_params",
    "share_servo_rate",
    "timer_group_moves",
    "timer_group_warnings",
]

#: PWM timer groups (outputs sharing one rate; the highest index written sets it), section 8.
#: Board label -> PWM timer groups, from the one board table (flightmix.firmware._boards).
TIMER_GROUPS: dict[str, tuple[tuple[int, ...], ...]] = {
    b.label: b.timer_groups for b in BOARDS.values()
}


def board_table(af: Airframe, mixer: NDArray[np.float64], board: Board, lifts: bool) -> MixerTable:
    """The mixer ``mixer`` (actuator x wrench input) of ``af`` as the firmware holds it on
    ``board``; without lift (``lifts`` false: Fz not controlled) the motors share the servos'
    rate (:func:`share_servo_rate`).

    Raises
    ------
    DesignError
        The board's PWM timer groups would change what an actuator gets, or an actuator is on
        an output the board does not have (:func:`timer_group_moves`).
    """
    table = _table(af, mixer, board)
    if not lifts:
        table = share_servo_rate(table, board)
    moves = timer_group_moves(table, board)
    if moves:
        raise DesignError(f"{af.source or 'airframe'}: not designed: {'; '.join(moves)}")
    return table


def _table(af: Airframe, mixer: NDArray[np.float64], board: Board) -> MixerTable:
    """``mixer`` (actuator x wrench input) laid out input x output with each output's type
    and PWM rate (Hz), as the firmware holds it."""
    types = [OutputType.AUX] * N_MIXER_OUTPUTS
    rates: list[float | None] = [None] * N_MIXER_OUTPUTS
    matrix = np.zeros((N_INPUTS, N_MIXER_OUTPUTS), dtype=np.float64)
    for j, out in enumerate(af.outputs()):
        matrix[:6, out] = mixer[j]
    for r in af.rotors:
        types[r.output] = OutputType.MOTOR
        rates[r.output] = r.pwm_rate_hz
    for s in af.surfaces:
        types[s.output] = OutputType.SERVO
        rates[s.output] = s.pwm_rate_hz
    # An unused output takes the rate of the actuators on its timer (Varmint groups), so that it
    # does not change their rate; never 0 (the STM32 driver divides by it).
    final: list[float] = []
    for i in range(N_MIXER_OUTPUTS):
        given = rates[i]
        if given is None:
            group = board.group_of(i) if board.has_output(i) else (i,)
            used = {rate for j in group if (rate := rates[j]) is not None}
            given = used.pop() if len(used) == 1 else 50.0
        final.append(to_float32(given))
    return MixerTable(
        "custom", CUSTOM_MIXER_ID, tuple(types), tuple(final), matrix.astype(np.float32)
    )


def share_servo_rate(table: MixerTable, board: Board) -> MixerTable:
    """A fixed wing's motors on a timer group with servos take the servos' rate: an ESC reads
    50 Hz PWM, and a fixed wing's throttle needs no fast updates (check's pwm-group rules find
    this harmless); a servo driven at a motor's rate would not be."""
    rates = list(table.pwm_rate_hz)
    for group in board.timer_groups:
        servo = {rates[i] for i in group if table.output_types[i] == OutputType.SERVO}
        if len(servo) != 1:
            continue
        rate = servo.pop()
        for i in group:
            if table.output_types[i] == OutputType.MOTOR or table.output_types[i] == OutputType.AUX:
                rates[i] = rate
    return replace(table, pwm_rate_hz=tuple(rates))


def timer_group_moves(table: MixerTable, board: Board) -> list[str]:
    """What to move so that ``table``'s header works on ``board``: one line per problem, none
    when every actuator is on an output the board has and each PWM timer group drives actuators
    of one kind at one rate (the firmware runs a whole group at the rate of its highest output,
    so a motor and a servo, or two rates, on one timer change what one of them gets).

    >>> from flightmix.firmware import canned_mixer
    >>> timer_group_moves(canned_mixer("quad_x"), BOARDS["pixracer-pro"])
    []
    """
    used = {
        i: (table.output_types[i], float(table.pwm_rate_hz[i]))
        for i in range(N_MIXER_OUTPUTS)
        if table.output_types[i] != OutputType.AUX
    }
    free = [g for g in board.timer_groups if not any(i in used for i in g)]
    where = (
        f" (free on the {board.label}: {', '.join(board.group_label(g) for g in free)})"
        if free
        else ""
    )
    out: list[str] = []
    for group in board.timer_groups:
        kinds = {used[i] for i in group if i in used}
        if len({rate for _, rate in kinds}) < 2:
            continue  # one rate: what each actuator asked for is what it gets
        # keep the kind/rate that holds the most outputs of the group; move the others
        count = {k: sum(1 for i in group if used.get(i) == k) for k in kinds}
        keep = max(kinds, key=lambda k: (count[k], k[0] == OutputType.MOTOR))
        movers = [i for i in group if i in used and used[i] != keep]
        listed = ", ".join(f"out{i} ({used[i][0].label} {used[i][1]:g} Hz)" for i in movers)
        out.append(
            f"{board.group_label(group)} share one PWM timer on the {board.label} but "
            f"drive {keep[0].label}s at {keep[1]:g} Hz and {listed}: move {listed} to a timer "
            f"group of {'its' if len(movers) == 1 else 'their'} own{where}"
        )
    beyond = [i for i in used if not board.has_output(i)]
    if beyond:
        out.append(
            f"the {board.label} has outputs 0..{board.n_outputs - 1}: move "
            f"{', '.join(f'out{i} ({used[i][0].label})' for i in beyond)} to an output it has"
        )
    return out


def mixer_params(
    af: Airframe,
    table: MixerTable,
    normalised: bool,
    secondary: bool,
    fixed_wing: int,
    rc_f_axis: int,
) -> ParamSet:
    """The parameters that load ``table`` as the primary (or ``secondary``) custom mixer: the
    mixer ids, USE_MOTOR_PARAM (0 when ``normalised``), the matrix and header, the shared motor
    model, the battery voltage (V), FIXED_WING, RC_F_AXIS and the default FAILSAFE_THR."""
    values: dict[str, object] = {}
    if secondary:
        values["SECONDARY_MIXER"] = CUSTOM_MIXER_ID
    else:
        values["PRIMARY_MIXER"] = CUSTOM_MIXER_ID
        values["SECONDARY_MIXER"] = NO_SECONDARY_ID
    values["USE_MOTOR_PARAM"] = 0 if normalised else 1
    prefix: Literal["PRI", "SEC"] = "SEC" if secondary else "PRI"
    for a in range(N_INPUTS):
        for b in range(N_MIXER_OUTPUTS):
            values[mixer_param(prefix, a, b)] = float(table.matrix[a, b])
    for i in range(N_MIXER_OUTPUTS):
        values[output_type_param(i)] = int(table.output_types[i])
        values[pwm_rate_param(i)] = table.pwm_rate_hz[i]
    values["NUM_MOTORS"] = len(af.rotors)
    values.update(RotorModel.of(af.propeller, af.motor, af.air_density).to_params())
    values["BATT_VOLT_MAX"] = af.battery_max_v
    values["FIXED_WING"] = fixed_wing
    values["RC_F_AXIS"] = rc_f_axis
    # The board refuses to arm a multirotor until FAILSAFE_THR is in 0..1 (firmware default -1):
    # write the documented safe default DEFAULT_FAILSAFE_THROTTLE (0.3, below a typical hover
    # throttle, so the vehicle sinks rather than climbs); ``--set FAILSAFE_THR=...`` changes it.
    values["FAILSAFE_THR"] = DEFAULT_FAILSAFE_THROTTLE
    return ParamSet.from_mapping(values)


def timer_group_warnings(table: MixerTable) -> list[str]:
    """One warning per PWM timer group of a known board (:data:`TIMER_GROUPS`) whose outputs
    ``table`` drives at different rates (the highest output's rate applies to all), and per
    board that lacks an output the table uses."""
    out: list[str] = []
    used_rates = {
        i: (table.output_types[i], table.pwm_rate_hz[i])
        for i in range(N_MIXER_OUTPUTS)
        if table.output_types[i] != OutputType.AUX
    }
    for board, groups in TIMER_GROUPS.items():
        for group in groups:
            rates = {used_rates[i][1] for i in group if i in used_rates}
            if len(rates) > 1:
                listed = ", ".join(
                    f"out{i} {used_rates[i][0].label} {used_rates[i][1]:g} Hz"
                    for i in group
                    if i in used_rates
                )
                out.append(
                    f"{board}: outputs {group[0]}..{group[-1]} share one PWM timer ({listed}): "
                    f"the highest output's rate ({table.pwm_rate_hz[group[-1]]:g} Hz) applies "
                    "to all of them"
                )
        n_outputs = max(max(g) for g in groups) + 1
        beyond = [i for i in used_rates if i >= n_outputs]
        if beyond:
            out.append(
                f"{board} boards have {n_outputs} outputs: "
                f"{', '.join(f'out{i}' for i in beyond)} {'does' if len(beyond) == 1 else 'do'}"
                " not exist there"
            )
    return out
