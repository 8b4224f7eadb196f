"""What a mismatch between the primary mixer and an airframe is, in words a builder can act on:
two outputs swapped, a whole row's sign flipped, one rotor designed with the other spin, one
entry with the wrong sign, an output mixed like another actuator, or other gains
(:func:`flightmix.check._rules_airframe.airframe_rules` finds where they differ)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from flightmix.check._airframe_compare import (
    REV,
    SIGN_RULE,
    TOLERANCE,
    applies_rev,
    near,
    normalise,
    row_scales,
)
from flightmix.check._airframes import Actuator, ExpectedAirframe, from_airframe
from flightmix.check._context import Context, input_label
from flightmix.check._findings import Finding, make
from flightmix.errors import FlightmixError
from flightmix.model import Spin
from flightmix.params import mixer_param

__all__ = [
    "explain",
    "mismatch",
    "row_flip",
    "single_swap",
    "spin_cause",
    "swap_like_flip",
    "swapped",
]


def swap_like_flip(
    p: NDArray[np.float64], r: int, common: list[int], ctx: Context
) -> tuple[int, int] | None:
    """Two outputs whose columns differ only in the sign of row ``r``: swapping them is the
    same as negating that row (a plus quad's front and back motors for pitch)."""
    for i, b in enumerate(common):
        for c in common[i + 1 :]:
            if ctx.types[b] != ctx.types[c]:
                continue
            mirrored = p[:, b].copy()
            mirrored[r] = -mirrored[r]
            others = [k for k in common if k not in (b, c)]
            if (
                np.allclose(mirrored, p[:, c], rtol=1e-6, atol=1e-12)
                and p[r, b] != 0
                and all(p[r, k] == 0 for k in others)
            ):
                return b, c
    return None


def single_swap(
    ctx: Context,
    p: NDArray[np.float64],
    y: NDArray[np.float64],
    rows: list[int],
    wrong: list[int],
    common: list[int],
    board_outs: list[int],
) -> tuple[int, int] | None:
    """The one transposition of two outputs of the same kind that makes every common output
    match the airframe, if there is one. Each candidate is renormalised as a whole, so that the
    row scales (medians over few entries, e.g. two on a plus quad's roll row) cannot hide it."""
    for i, b in enumerate(wrong):
        for c in wrong[i + 1 :]:
            if ctx.types[b] != ctx.types[c]:
                continue
            q = p.copy()
            q[:, [b, c]] = q[:, [c, b]]
            x = normalise(q, row_scales(q, y, board_outs))
            if all(near(x[rows, k], y[rows, k]) for k in common):
                return b, c
    return None


def swapped(ctx: Context, air: ExpectedAirframe, b: int, c: int, rows: list[int]) -> Finding:
    ab, ac = air.actuator_at(b), air.actuator_at(c)
    assert ab is not None and ac is not None
    return make(
        "airframe-swapped",
        f"outputs {b} and {c} are swapped: the mixer drives output {b} as the "
        f"airframe's {ac.label} and output {c} as its {ab.label}",
        f"swap the signal plugs of outputs {b} and {c}"
        + (f" (or exchange columns {b} and {c} of PRI_MIXER_a_b)" if ctx.primary_is_custom else ""),
        [*(mixer_param("PRI", r, b) for r in rows), *(mixer_param("PRI", r, c) for r in rows)],
        lines=ctx.lines,
    )


def _expected(y: NDArray[np.float64], scale: NDArray[np.float64], r: int, b: int) -> float:
    """The board-unit gain the airframe needs at (``r``, ``b``): ``scale`` is per entry."""
    return float(y[r, b] * scale[r, b])


def _rev_fix(ctx: Context, r: int) -> str | None:
    """On the fixed-wing path a torque row's sign is REV_*: the fix is to toggle it."""
    if applies_rev(ctx) and r in REV:
        rev = REV[r]
        return f"set {rev} = {0 if ctx.params.int_value(rev) else 1} (or reverse the servo)"
    return None


_CANNED_FIX = (
    "a canned mixer's gains cannot be changed: wire the actuators as its layout has them "
    "(`flightmix plot` draws it), or use a custom mixer (PRIMARY_MIXER = 11)"
)


def _row_fix(ctx: Context, r: int, common: list[int]) -> str:
    rev = _rev_fix(ctx, r)
    if rev is not None:
        return rev
    if not ctx.primary_is_custom:
        return _CANNED_FIX
    return f"negate row {r} (PRI_MIXER_{r}_b for outputs {', '.join(map(str, common))})"


def _entry_fix(ctx: Context, r: int, b: int, want: float) -> str:
    rev = _rev_fix(ctx, r)
    if rev is not None:
        return rev
    if not ctx.primary_is_custom:
        return f"check what is wired to output {b}; " + _CANNED_FIX
    return f"set {mixer_param('PRI', r, b)} = {want:.4g}"


def row_flip(ctx: Context, air: ExpectedAirframe, r: int, common: list[int]) -> Finding:
    names = [mixer_param("PRI", r, b) for b in common]
    fix = _row_fix(ctx, r, common)
    if applies_rev(ctx) and r in REV:
        rev = REV[r]
        return make(
            SIGN_RULE[r] if r != 5 else "airframe-mismatch",
            f"{input_label(r)} is reversed on every surface against the airframe {air.name}: a "
            f"command moves the vehicle the other way (with {rev} = {ctx.params.int_value(rev)})",
            fix,
            [rev, *names],
            lines=ctx.lines,
        )
    if r == 5:
        if ctx.primary_is_custom:
            fix = (
                "correct the mixer: negate row 5 (PRI_MIXER_5_b for outputs "
                f"{', '.join(map(str, common))}), or redesign it from the airframe "
                "(flightmix design AIRFRAME)"
            )
        else:
            fix = (
                "the canned mixer expects every rotor the other way round: reverse every motor "
                "(swap two of its three wires) and propeller"
            )
        return make(
            "airframe-spin-reversed",
            f"the yaw row has the opposite sign on every motor against the airframe {air.name}: "
            "the mixer drives every rotor as if it spun the other way, so yaw is reversed and "
            "the vehicle spins up on take-off",
            fix,
            names,
            lines=ctx.lines,
        )
    if r in (3, 4):
        what = "roll" if r == 3 else "pitch"
        return make(
            SIGN_RULE[r],
            f"{what} is reversed on every output against the airframe {air.name}: the controller "
            f"pushes the vehicle further over and it flips on take-off",
            fix,
            names,
            lines=ctx.lines,
        )
    return make(
        "airframe-mismatch",
        f"{input_label(r)} is reversed on every output against the airframe {air.name}",
        fix,
        names,
        lines=ctx.lines,
    )


def _other_spin(spin: str) -> Spin:
    return "CW" if spin == "CCW" else "CCW"


def _spin_entry(
    ctx: Context,
    air: ExpectedAirframe,
    a: Actuator,
    b: int,
    name: str,
    have: float,
    want: float,
    normalised_gain: float,
) -> Finding:
    """One rotor's yaw gain with the wrong sign. The mixer (not the rotor) is wrong for a custom
    primary: a corrupted entry, whatever the rotor does; a canned mixer cannot be changed, so
    there the rotor must spin as its layout has it."""
    assert a.spin is not None
    other = _other_spin(a.spin)
    # A positive yaw gain is what a CCW rotor needs (its drag torque is clockwise, +Qz, seen
    # from above); say which spin the gain belongs to only when it is not the rotor's own.
    gain_spin = "CCW" if normalised_gain > 0 else "CW"
    like = f": the mixer drives it like a {other} rotor" if gain_spin == other else ""
    message = (
        f"output {b} ({a.label}): the yaw gain {name} = {have:+.3g} has the wrong sign for the "
        f"airframe {air.name} (it needs about {want:+.3g}){like}: the yaw torques do not cancel "
        "and the vehicle spins up on take-off"
    )
    if ctx.primary_is_custom:
        fix = (
            f"correct the mixer: set {name} = {want:.4g}, or redesign it from the airframe "
            "(flightmix design AIRFRAME)"
        )
    elif gain_spin == other:
        fix = (
            f"the canned mixer expects a {other} rotor on output {b}: make that rotor spin "
            f"{other} (swap two of its three motor wires and fit a {other} propeller), or wire "
            "the rotors as its layout has them (`flightmix plot` draws it)"
        )
    else:
        fix = f"check what is wired to output {b}; " + _CANNED_FIX
    return make("airframe-spin-reversed", message, fix, [name], lines=ctx.lines)


def spin_cause(
    ctx: Context,
    air: ExpectedAirframe,
    common: list[int],
    rows: list[int],
    p: NDArray[np.float64],
    air_cols: NDArray[np.float64],
) -> Finding | None:
    """The mixer is the airframe's own design but for one rotor spinning the other way (it was
    designed from an airframe file with that spin wrong): name that rotor."""
    model = air.airframe
    if model is None or len(model.rotors) < 2:
        return None
    air_outs = sorted(a.output for a in air.actuators if ctx.board.has_output(a.output))
    board_outs = sorted(ctx.motors + ctx.servos)
    for i, rotor in enumerate(model.rotors):
        if rotor.output not in common:
            continue
        other = _other_spin(rotor.spin)
        flipped_rotors = list(model.rotors)
        flipped_rotors[i] = replace(rotor, spin=other)
        try:
            flipped = from_airframe(replace(model, rotors=tuple(flipped_rotors)))
        except FlightmixError:
            continue
        g = flipped.gains_for(ctx.physical) / air_cols[None, :]
        y = normalise(g, row_scales(g, g, air_outs))
        x = normalise(p, row_scales(p, g, board_outs))
        if not all(near(x[rows, b], y[rows, b]) for b in common):
            continue
        a = air.actuator_at(rotor.output)
        assert a is not None
        if ctx.primary_is_custom:
            fix = (
                f"redesign the mixer from the airframe (flightmix design AIRFRAME); if that "
                f"rotor really spins {other}, correct {model.where(f'rotors[{i}].spin')} instead"
            )
        else:
            fix = (
                f"the canned mixer expects it {other}: make that rotor spin {other} (swap two "
                f"of its three motor wires and fit a {other} propeller)"
            )
        return make(
            "airframe-spin-reversed",
            f"the mixer is the one for the airframe {air.name} with its {a.label} on output "
            f"{rotor.output} spinning {other}, but the airframe has that rotor {rotor.spin}: "
            "every output's gains are off, the yaw torques do not cancel and the vehicle spins "
            "up on take-off",
            fix,
            [mixer_param("PRI", 5, b) for b in common],
            lines=ctx.lines,
        )
    return None


def explain(
    ctx: Context,
    air: ExpectedAirframe,
    b: int,
    rows: list[int],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    scale: NDArray[np.float64],
    common: list[int],
) -> Finding | None:
    """A single sign flip at output ``b``, or output ``b`` mixed like another actuator."""
    a = air.actuator_at(b)
    assert a is not None
    diff = [r for r in rows if not near(x[r, b], y[r, b])]
    flips = [r for r in diff if near(-x[r, b], y[r, b]) and abs(y[r, b]) > TOLERANCE]
    if len(diff) == 1 and flips == diff and diff[0] in SIGN_RULE:
        r = diff[0]
        name = mixer_param("PRI", r, b)
        want = _expected(y, scale, r, b)
        have = float(ctx.primary[r, b])
        if r == 5 and a.kind == "motor" and a.spin is not None:
            return _spin_entry(ctx, air, a, b, name, have, want, float(x[5, b]))
        what = {3: "roll", 4: "pitch", 5: "yaw"}[r]
        rev = REV.get(r)
        outcome = "turns the wrong way" if r == 5 else "flips on take-off"
        if rev and applies_rev(ctx) and ctx.params.int_value(rev):
            acts = f"{name} = {have:+.3g} acts as {-have:+.3g} with {rev} = 1"
        else:
            acts = f"{name} = {have:+.3g}"
        return make(
            SIGN_RULE[r] if r != 5 else "airframe-mismatch",
            f"output {b} ({a.label}): the {what} gain {acts}, the wrong sign for the airframe "
            f"{air.name} (it needs about {want:+.3g}): the vehicle {outcome}",
            _entry_fix(ctx, r, b, want),
            [name],
            lines=ctx.lines,
        )
    like = [c for c in common if c != b and near(x[rows, b], y[rows, c])]
    if like:
        c = like[0]
        other = air.actuator_at(c)
        assert other is not None
        return make(
            "airframe-swapped",
            f"output {b} is mixed as the airframe's {other.label} (on output {c}), but its "
            f"{a.label} is on output {b}: the vehicle flips on take-off",
            f"give column {b} the gains of the {a.label} (or move the plugs to match)",
            [mixer_param("PRI", r, b) for r in rows],
            lines=ctx.lines,
        )
    return None


def mismatch(
    ctx: Context,
    air: ExpectedAirframe,
    b: int,
    rows: list[int],
    x: NDArray[np.float64],
    y: NDArray[np.float64],
    scale: NDArray[np.float64],
) -> Finding:
    a = air.actuator_at(b)
    assert a is not None
    diff = [r for r in rows if not near(x[r, b], y[r, b])]
    names = [mixer_param("PRI", r, b) for r in diff]
    shown = ", ".join(
        f"{mixer_param('PRI', r, b)} = {float(ctx.primary[r, b]):+.3g} "
        f"(needs about {_expected(y, scale, r, b):+.3g})"
        for r in diff
    )
    signs_differ = any(
        np.sign(round(x[r, b], 6)) != np.sign(round(y[r, b], 6))
        and max(abs(x[r, b]), abs(y[r, b])) > TOLERANCE
        for r in diff
    )
    if signs_differ:
        return make(
            "airframe-mismatch",
            f"output {b} ({a.label}) does not match the airframe {air.name}: {shown}",
            "rebuild the matrix from the airframe, or check which actuator is on this output",
            names,
            lines=ctx.lines,
        )
    return make(
        "airframe-gain",
        f"output {b} ({a.label}) has the airframe's signs but not its proportions: {shown}",
        "rebuild the matrix from the airframe geometry",
        names,
        lines=ctx.lines,
    )
