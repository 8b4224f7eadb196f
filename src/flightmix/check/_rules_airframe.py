"""Rules comparing the primary mixer with an airframe: the mistakes that flip a vehicle on
take-off (motors swapped between outputs, a spin reversed, a roll or pitch sign flipped, a motor
on the wrong output), and motor parameters that differ from the airframe's.

The comparison is on signs and proportions: each wrench row (Fx..Qz) of the board's mixer and of
the gains the airframe needs (the canned table of a layout name, or the pseudo-inverse of an
airframe file's effectiveness) is divided by a typical entry, and entries then compare within
:data:`TOLERANCE`. On the fixed-wing path the REV_* reversals are applied to the board's rows
first, as the firmware negates the torque inputs.

A physical mixer (USE_MOTOR_PARAM = 1) has motor columns in Omega^2 (thousands per N m) and servo
columns in deflections (hundredths per N m): before the rows are compared its motor columns are
divided by the full-scale Omega_max^2 of the shared motor model (the airframe's, or the board's
without an airframe file), so that every column is in actuator-normalised units and a servo
gain counts as much as a motor's.

The comparison is in :mod:`flightmix.check._airframe_compare`, the words for each kind of
mismatch in :mod:`flightmix.check._airframe_causes`, the motor parameters' rule in
:mod:`flightmix.check._rules_motor_airframe`.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import replace

import numpy as np

from flightmix.check import _airframe_causes as causes
from flightmix.check._airframe_compare import (
    KIND_TYPE,
    TOLERANCE,
    Comparison,
    compared,
    near,
)
from flightmix.check._airframes import Actuator, ExpectedAirframe
from flightmix.check._context import Context
from flightmix.check._findings import Finding, make
from flightmix.params import mixer_param, output_type_param

__all__ = ["airframe_rules", "secondary_airframe"]


def airframe_rules(ctx: Context) -> Iterator[Finding]:
    """``airframe-output``, ``airframe-swapped``, ``airframe-spin-reversed``,
    ``airframe-roll-sign``, ``airframe-pitch-sign``, ``airframe-mismatch``, ``airframe-gain``."""
    air = ctx.airframe
    if air is None or ctx.mixer is None:
        return
    cmp = compared(ctx, air)
    common, unmatched_air = _common_outputs(ctx, air)
    yield from _output_kind_findings(ctx, air, cmp, unmatched_air)
    if not common or not cmp.rows:
        return
    yield from _row_sign_findings(ctx, air, cmp, common)
    yield from _per_output_findings(ctx, air, cmp, common)


def _common_outputs(ctx: Context, air: ExpectedAirframe) -> tuple[list[int], list[Actuator]]:
    """The airframe's outputs the board drives as the same actuator kind, and its actuators the
    board drives as another kind (outputs not on the board are left to output-not-on-board)."""
    common: list[int] = []
    unmatched_air: list[Actuator] = []
    for a in air.actuators:
        if not ctx.board.has_output(a.output):
            continue  # output-not-on-board reports the mixer's side
        if ctx.types[a.output] == KIND_TYPE[a.kind]:
            common.append(a.output)
        else:
            unmatched_air.append(a)
    return common, unmatched_air


def _output_kind_findings(
    ctx: Context, air: ExpectedAirframe, cmp: Comparison, unmatched_air: list[Actuator]
) -> Iterator[Finding]:
    """``airframe-output``: an actuator on an output the mixer drives as another kind (and the
    output mixed like it, if any), or an output the mixer drives that the airframe leaves empty."""
    lines, rows, close = ctx.lines, cmp.rows, cmp.close
    unmatched_board = [b for b in cmp.board_outs if air.actuator_at(b) is None]
    for a in unmatched_air:
        twin = next((b for b in unmatched_board if close(b, a.output)), None)
        driven = ctx.types[a.output].label
        if twin is not None:
            message = (
                f"the airframe's {a.label} is on output {a.output}, but the mixer drives output "
                f"{a.output} as {driven} and mixes output {twin} like that rotor: it never gets "
                f"the commands meant for it"
            )
            fix = (
                f"plug it into output {twin}, or move column {twin} of the matrix to output "
                f"{a.output} with {output_type_param(a.output)} = {int(KIND_TYPE[a.kind])}"
            )
        else:
            message = (
                f"the airframe's {a.label} is on output {a.output}, but the mixer drives output "
                f"{a.output} as {driven}: it never gets a {a.kind} command"
            )
            fix = (
                f"set {output_type_param(a.output)} = {int(KIND_TYPE[a.kind])} and fill its column"
            )
        yield make(
            "airframe-output",
            message,
            fix,
            [output_type_param(a.output), *(mixer_param("PRI", r, a.output) for r in rows)],
            lines=lines,
        )
    for b in unmatched_board:
        if not np.any(cmp.p[:, b] != 0):
            continue
        if any(a.output != b and close(b, a.output) for a in unmatched_air):
            continue  # reported above with its twin
        yield make(
            "airframe-output",
            f"the mixer drives output {b} as a {ctx.types[b].label}, but the airframe "
            f"{air.name} has nothing on output {b}",
            f"set {output_type_param(b)} = 0 and zero its column, or add the actuator to the "
            "airframe",
            [output_type_param(b), *(mixer_param("PRI", r, b) for r in rows)],
            lines=lines,
        )


def _row_sign_findings(
    ctx: Context, air: ExpectedAirframe, cmp: Comparison, common: list[int]
) -> Iterator[Finding]:
    """A whole row with the wrong sign on every common output (the row of ``cmp.x`` is negated
    for the per-output rules, so that they do not report it again)."""
    x, y = cmp.x, cmp.y
    for r in cmp.rows:
        sig = [b for b in common if abs(y[r, b]) > TOLERANCE]
        if len(sig) < 2:
            continue
        same = near(x[r, common], y[r, common])
        flipped = near(-x[r, common], y[r, common])
        if same or not flipped:
            continue
        x[r] = -x[r]
        flip = causes.row_flip(ctx, air, r, common)
        pair = causes.swap_like_flip(cmp.p, r, common, ctx)
        if pair is not None:
            b, c = pair
            flip = replace(
                flip,
                message=f"{flip.message} (the same as outputs {b} and {c} swapped)",
                fix=f"{flip.fix}; or, if outputs {b} and {c} are plugged into each other's "
                f"{ctx.types[b].label}s, swap their signal plugs",
            )
        yield flip


def _per_output_findings(
    ctx: Context, air: ExpectedAirframe, cmp: Comparison, common: list[int]
) -> Iterator[Finding]:
    """The outputs that still differ: one swap that explains them all, swapped pairs, a rotor
    designed with the other spin, one output's own mistake, or a mixer for another airframe."""
    lines, rows, close, p, x, y = ctx.lines, cmp.rows, cmp.close, cmp.p, cmp.x, cmp.y
    wrong = [b for b in common if not close(b, b)]
    done: set[int] = set()
    pair = causes.single_swap(ctx, p, y, rows, wrong, common, cmp.board_outs)
    if pair is not None:
        yield causes.swapped(ctx, air, *pair, rows)
        return  # that one swap explains every output
    for i, b in enumerate(wrong):
        for c in wrong[i + 1 :]:
            if b in done or c in done or ctx.types[b] != ctx.types[c]:
                continue
            if close(b, c) and close(c, b):
                done.update((b, c))
                yield causes.swapped(ctx, air, b, c, rows)
    if len(wrong) - len(done) >= 2:
        cause = causes.spin_cause(ctx, air, common, rows, p, cmp.air_cols)
        if cause is not None:
            yield cause
            return
    generic: list[int] = []
    for b in wrong:
        if b in done:
            continue
        found = causes.explain(ctx, air, b, rows, x, y, cmp.scale, common)
        if found is None:
            generic.append(b)
        else:
            yield found
    if len(generic) >= 3 and len(generic) > len(common) / 2:
        yield make(
            "airframe-mismatch",
            f"the mixer does not match the airframe {air.name}: {len(generic)} of {len(common)} "
            f"outputs ({', '.join(map(str, generic))}) have other gains than it needs",
            f"is it the right mixer? Choose the mixer of the {air.name} layout, or design one "
            "from the airframe",
            [mixer_param("PRI", r, b) for b in generic for r in rows],
            lines=lines,
        )
    else:
        for b in generic:
            yield causes.mismatch(ctx, air, b, rows, x, y, cmp.scale)


_SECONDARY_RULE = {"airframe-gain": "secondary-airframe-gain"}


def secondary_airframe(ctx: Context) -> Iterator[Finding]:
    """``secondary-airframe``, ``secondary-airframe-gain``: the secondary mixer (SECONDARY_MIXER
    0..11, not the primary's copy) compared with the airframe by the same rules as the primary.

    The secondary mixes offboard commands on every row that RC override (the RC_ATT_OVRD_CHN
    and RC_THR_OVRD_CHN switches, or sticks moved by more than RC_OVRD_DEV) does not take, so a
    secondary wired for another airframe flips the vehicle as soon as offboard control starts,
    however well the primary flies it. It has no header of its own: the primary's is used.
    A secondary equal to the primary on Fx..Qz is left to the primary's findings."""
    air = ctx.airframe
    if air is None or ctx.mixer is None or ctx.secondary is None or not ctx.secondary_valid:
        return
    if np.allclose(ctx.secondary[:6], ctx.primary[:6], rtol=1e-6, atol=0.0):
        return
    primary_messages = {f.message for f in airframe_rules(ctx)}
    as_secondary = replace(ctx, primary=ctx.secondary, primary_id=ctx.secondary_id)
    used = (
        f"the secondary mixer, SECONDARY_MIXER = {ctx.mixer_label(ctx.secondary_id)}, which "
        "mixes offboard commands on the rows RC override does not take"
    )
    # With a primary that matches the airframe the wiring is right: only the secondary's table
    # is to change (the primary's own fix, e.g. "swap the plugs", would break the primary).
    own_fix = (
        "the primary matches the airframe, so the wiring is right: correct the secondary "
        "(flightmix design AIRFRAME --secondary --merge THIS_FILE), or set SECONDARY_MIXER = "
        "255 to mix offboard commands with the primary"
    )
    for f in airframe_rules(as_secondary):
        if f.message in primary_messages:
            continue  # the header's own fault, reported once for the primary
        message = _as_secondary_text(f.message)
        message = message.replace("the mixer", "the secondary", 1)
        if not primary_messages:
            fix: str | None = own_fix
        else:
            fix = None if f.fix is None else _as_secondary_text(f.fix)
        yield make(
            _SECONDARY_RULE.get(f.rule, "secondary-airframe"),
            f"{used}: {message}",
            fix,
            ["SECONDARY_MIXER", *(_as_secondary_text(p) for p in f.params)],
            lines=ctx.lines,
        )


def _as_secondary_text(text: str) -> str:
    """A primary finding's text about the secondary: its matrix entries are SEC_MIXER_a_b, and
    a canned table is changed by choosing a custom SECONDARY_MIXER."""
    out = text.replace("PRI_MIXER_a_b", "SEC_MIXER_a_b").replace("PRIMARY_MIXER", "SECONDARY_MIXER")
    out = re.sub(r"PRI_MIXER_(\d)", r"SEC_MIXER_\1", out)
    return out.replace("flightmix design AIRFRAME", "flightmix design --secondary AIRFRAME")
