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
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator, Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray

from flightmix.check._airframes import Actuator, ExpectedAirframe, from_airframe
from flightmix.check._context import Context, input_label, motor_speed
from flightmix.check._findings import Finding, make
from flightmix.errors import FlightmixError
from flightmix.firmware import OutputType
from flightmix.model import Airframe, RotorModel, Spin
from flightmix.params import mixer_param, output_type_param

#: Row-normalised gains closer than this (relative above 1) count as equal.
TOLERANCE = 0.25
#: Relative difference above which a motor or propeller parameter differs from the airframe's.
PARAM_TOLERANCE = 0.01

_REV = {3: "REV_AILERON", 4: "REV_ELEVATOR", 5: "REV_RUDDER"}
_SIGN_RULE = {3: "airframe-roll-sign", 4: "airframe-pitch-sign", 5: "airframe-spin-reversed"}
_KIND_TYPE = {"motor": OutputType.MOTOR, "servo": OutputType.SERVO}


def _applies_rev(ctx: Context) -> bool:
    """REV_* count only against an airframe file (its surfaces' torque signs say how each servo
    is mounted); a canned layout says nothing about servo directions."""
    air = ctx.airframe
    return ctx.fixed_wing_flag and air is not None and air.airframe is not None


def _board_rows(ctx: Context) -> NDArray[np.float64]:
    """The primary's rows Fx..Qz as they act: REV_* negate Qx/Qy/Qz on the fixed-wing path."""
    m = np.array(ctx.primary[:6], dtype=np.float64)
    if _applies_rev(ctx):
        for row, name in _REV.items():
            if ctx.params.int_value(name):
                m[row] = -m[row]
    return m


def _motor_full_scale(ctx: Context, air: ExpectedAirframe) -> float | None:
    """Omega_max^2 (rad^2/s^2) of the shared motor model at full battery: the airframe file's
    (what a mixer designed from it was scaled with), else the board's MOTOR_*/PROP_* values;
    None when they give no speed."""
    model = air.airframe
    if model is not None:
        omega = RotorModel.of(model.propeller, model.motor, model.air_density).omega(
            model.battery_max_v
        )
    else:
        found = motor_speed(RotorModel.from_params(ctx.params), ctx.value("BATT_VOLT_MAX"))
        omega = 0.0 if found is None else found
    full = omega * omega
    return full if math.isfinite(full) and full > 0 else None


def _column_scales(
    ctx: Context, air: ExpectedAirframe
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """What each column of the board's mixer and of the airframe's gains is divided by to bring
    them to actuator-normalised units: Omega_max^2 for the motor columns of a physical mixer
    (and of the airframe's physical gains), 1 elsewhere. Returns (board, airframe) scales."""
    n = ctx.primary.shape[1]
    board = np.ones(n)
    expected = np.ones(n)
    if not ctx.physical:
        return board, expected
    full = _motor_full_scale(ctx, air)
    if full is None:
        return board, expected
    for b in range(n):
        if ctx.types[b] == OutputType.MOTOR:
            board[b] = full
        a = air.actuator_at(b)
        if air.airframe is not None and a is not None and a.kind == "motor":
            expected[b] = full  # a canned layout's table is in throttle units already
    return board, expected


def _row_scales(
    m: NDArray[np.float64], reference: NDArray[np.float64], cols: Sequence[int]
) -> NDArray[np.float64]:
    """Per row, the median |entry| of ``m`` over the columns where ``reference`` (the airframe's
    gains) is significant: robust to one wrong entry and to small trim entries."""
    scale = np.zeros(m.shape[0])
    if not cols:
        return scale
    for r in range(m.shape[0]):
        ref = np.abs(reference[r, list(cols)])
        if ref.max() <= 0:
            v = np.abs(m[r, list(cols)])
            scale[r] = float(v.max())
            continue
        picked = [c for c, e in zip(cols, ref, strict=True) if e > 0.2 * ref.max()]
        v = np.abs(m[r, picked])
        scale[r] = (
            float(np.median(v)) if np.median(v) > 0 else float(np.abs(m[r, list(cols)]).max())
        )
    return scale


def _normalise(m: NDArray[np.float64], scale: NDArray[np.float64]) -> NDArray[np.float64]:
    safe = np.where(scale > 0, scale, 1.0)
    return m / safe[:, None]


def _near(a: NDArray[np.float64] | float, b: NDArray[np.float64] | float) -> bool:
    """Row-normalised gains ``a`` close to ``b``: within :data:`TOLERANCE` x max(1, |b|)."""
    diff = np.abs(np.asarray(a) - np.asarray(b))
    return bool(np.all(diff <= TOLERANCE * np.maximum(1.0, np.abs(np.asarray(b)))))


def airframe_rules(ctx: Context) -> Iterator[Finding]:
    """``airframe-output``, ``airframe-swapped``, ``airframe-spin-reversed``,
    ``airframe-roll-sign``, ``airframe-pitch-sign``, ``airframe-mismatch``, ``airframe-gain``."""
    air = ctx.airframe
    if air is None or ctx.mixer is None:
        return
    lines = ctx.lines
    board_outs = sorted(ctx.motors + ctx.servos)
    air_outs = sorted(a.output for a in air.actuators if ctx.board.has_output(a.output))
    board_cols, air_cols = _column_scales(ctx, air)
    p = _board_rows(ctx) / board_cols[None, :]
    gains = air.gains_for(ctx.physical) / air_cols[None, :]
    x_scale = _row_scales(p, gains, board_outs)
    x = _normalise(p, x_scale)
    y = _normalise(gains, _row_scales(gains, gains, air_outs))
    # What a normalised entry (row r, column b) is in the board's units.
    scale = x_scale[:, None] * board_cols[None, :]
    big = float(np.abs(gains).max()) if gains.size else 0.0
    rows = [
        r for r in range(6)
        if x_scale[r] > 0 and (np.abs(gains[r]).max() > 1e-9 * big or r in (2, 3, 4, 5))
    ]  # fmt: skip

    def close(b: int, c: int) -> bool:
        return _near(x[rows, b], y[rows, c])

    # -- outputs: the same actuator kind on both sides ----------------------------------------
    common: list[int] = []
    unmatched_air: list[Actuator] = []
    for a in air.actuators:
        if not ctx.board.has_output(a.output):
            continue  # output-not-on-board reports the mixer's side
        if ctx.types[a.output] == _KIND_TYPE[a.kind]:
            common.append(a.output)
        else:
            unmatched_air.append(a)
    unmatched_board = [b for b in board_outs if air.actuator_at(b) is None]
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
                f"{a.output} with {output_type_param(a.output)} = {int(_KIND_TYPE[a.kind])}"
            )
        else:
            message = (
                f"the airframe's {a.label} is on output {a.output}, but the mixer drives output "
                f"{a.output} as {driven}: it never gets a {a.kind} command"
            )
            fix = (
                f"set {output_type_param(a.output)} = {int(_KIND_TYPE[a.kind])} and fill its column"
            )
        yield make(
            "airframe-output",
            message,
            fix,
            [output_type_param(a.output), *(mixer_param("PRI", r, a.output) for r in rows)],
            lines=lines,
        )
    for b in unmatched_board:
        if not np.any(p[:, b] != 0):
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
    if not common or not rows:
        return

    # -- whole rows with the wrong sign ----------------------------------------------------------
    for r in rows:
        sig = [b for b in common if abs(y[r, b]) > TOLERANCE]
        if len(sig) < 2:
            continue
        same = _near(x[r, common], y[r, common])
        flipped = _near(-x[r, common], y[r, common])
        if same or not flipped:
            continue
        x[r] = -x[r]
        flip = _row_flip(ctx, air, r, common)
        pair = _swap_like_flip(p, r, common, ctx)
        if pair is not None:
            b, c = pair
            flip = replace(
                flip,
                message=f"{flip.message} (the same as outputs {b} and {c} swapped)",
                fix=f"{flip.fix}; or, if outputs {b} and {c} are plugged into each other's "
                f"{ctx.types[b].label}s, swap their signal plugs",
            )
        yield flip

    # -- per output ------------------------------------------------------------------------------
    wrong = [b for b in common if not close(b, b)]
    done: set[int] = set()
    pair = _single_swap(ctx, p, y, rows, wrong, common, board_outs)
    if pair is not None:
        yield _swapped(ctx, air, *pair, rows)
        return  # that one swap explains every output
    for i, b in enumerate(wrong):
        for c in wrong[i + 1 :]:
            if b in done or c in done or ctx.types[b] != ctx.types[c]:
                continue
            if close(b, c) and close(c, b):
                done.update((b, c))
                yield _swapped(ctx, air, b, c, rows)
    if len(wrong) - len(done) >= 2:
        cause = _spin_cause(ctx, air, common, rows, p, air_cols)
        if cause is not None:
            yield cause
            return
    generic: list[int] = []
    for b in wrong:
        if b in done:
            continue
        found = _explain(ctx, air, b, rows, x, y, scale, common)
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
            yield _mismatch(ctx, air, b, rows, x, y, scale)


def _swap_like_flip(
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


def _single_swap(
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
            x = _normalise(q, _row_scales(q, y, board_outs))
            if all(_near(x[rows, k], y[rows, k]) for k in common):
                return b, c
    return None


def _swapped(ctx: Context, air: ExpectedAirframe, b: int, c: int, rows: list[int]) -> Finding:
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
    if _applies_rev(ctx) and r in _REV:
        rev = _REV[r]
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


def _row_flip(ctx: Context, air: ExpectedAirframe, r: int, common: list[int]) -> Finding:
    names = [mixer_param("PRI", r, b) for b in common]
    fix = _row_fix(ctx, r, common)
    if _applies_rev(ctx) and r in _REV:
        rev = _REV[r]
        return make(
            _SIGN_RULE[r] if r != 5 else "airframe-mismatch",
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
            _SIGN_RULE[r],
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


def _spin_cause(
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
        y = _normalise(g, _row_scales(g, g, air_outs))
        x = _normalise(p, _row_scales(p, g, board_outs))
        if not all(_near(x[rows, b], y[rows, b]) for b in common):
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


def _explain(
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
    diff = [r for r in rows if not _near(x[r, b], y[r, b])]
    flips = [r for r in diff if _near(-x[r, b], y[r, b]) and abs(y[r, b]) > TOLERANCE]
    if len(diff) == 1 and flips == diff and diff[0] in _SIGN_RULE:
        r = diff[0]
        name = mixer_param("PRI", r, b)
        want = _expected(y, scale, r, b)
        have = float(ctx.primary[r, b])
        if r == 5 and a.kind == "motor" and a.spin is not None:
            return _spin_entry(ctx, air, a, b, name, have, want, float(x[5, b]))
        what = {3: "roll", 4: "pitch", 5: "yaw"}[r]
        rev = _REV.get(r)
        outcome = "turns the wrong way" if r == 5 else "flips on take-off"
        if rev and _applies_rev(ctx) and ctx.params.int_value(rev):
            acts = f"{name} = {have:+.3g} acts as {-have:+.3g} with {rev} = 1"
        else:
            acts = f"{name} = {have:+.3g}"
        return make(
            _SIGN_RULE[r] if r != 5 else "airframe-mismatch",
            f"output {b} ({a.label}): the {what} gain {acts}, the wrong sign for the airframe "
            f"{air.name} (it needs about {want:+.3g}): the vehicle {outcome}",
            _entry_fix(ctx, r, b, want),
            [name],
            lines=ctx.lines,
        )
    like = [c for c in common if c != b and _near(x[rows, b], y[rows, c])]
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


def _mismatch(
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
    diff = [r for r in rows if not _near(x[r, b], y[r, b])]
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


def motor_params_airframe(ctx: Context) -> Iterator[Finding]:
    """``motor-params-airframe``: board motor and propeller parameters vs the airframe file."""
    air = ctx.airframe
    if air is None or air.airframe is None or not ctx.use_motor_param or ctx.mixer is None:
        return
    model = air.airframe
    wanted = RotorModel.of(model.propeller, model.motor, model.air_density).to_params()
    # MOTOR_KV first: the most common slip (rpm/V for V s/rad) leads the message.
    pairs = {"MOTOR_KV": wanted.pop("MOTOR_KV"), **wanted, "BATT_VOLT_MAX": model.battery_max_v}
    yield from _own_rotor_models(ctx, air, model)
    differ = []
    for name, want in pairs.items():
        have = ctx.value(name)
        if abs(have - want) > PARAM_TOLERANCE * max(abs(want), 1e-9):
            differ.append((name, have, want))
    if not differ:
        return
    shown = ", ".join(f"{n} = {h:.4g} (airframe {w:.4g})" for n, h, w in differ)
    yield make(
        "motor-params-airframe",
        f"USE_MOTOR_PARAM = 1 computes throttle from the board's motor parameters, and they "
        f"differ from the airframe {air.name}'s: {shown}",
        "set them to the airframe's values",
        [n for n, _, _ in differ],
        lines=ctx.lines,
    )


def _own_rotor_models(ctx: Context, air: ExpectedAirframe, model: Airframe) -> Iterator[Finding]:
    """Rotors with their own motor or propeller: USE_MOTOR_PARAM = 1 converts every motor
    output with the one shared model, so their speed (and thrust) is not what the mixer asks."""
    rho, volts = model.air_density, model.battery_max_v
    shared = RotorModel.of(model.propeller, model.motor, rho).omega(volts)
    for i, rotor in enumerate(model.rotors):
        prop, motor = model.rotor_propeller(i), model.rotor_motor(i)
        own = [
            what
            for what, mine, common in (
                ("motor", motor, model.motor),
                ("propeller", prop, model.propeller),
            )
            if not _same_model(mine, common)
        ]
        if not own:
            continue
        a = air.actuator_at(rotor.output)
        label = a.label if a is not None else f"rotor {i + 1}"
        speed = RotorModel.of(prop, motor, rho).omega(volts)
        ratio = (speed / shared) ** 2 if shared > 0 else math.inf
        yield make(
            "motor-params-airframe",
            f"the airframe's {label} on output {rotor.output} has its own "
            f"{' and '.join(own)}, but USE_MOTOR_PARAM = 1 turns every motor output into a "
            "throttle with the one shared MOTOR_*/PROP_* model: at full throttle it turns at "
            f"{speed:.0f} rad/s where that model says {shared:.0f} rad/s, so it gives "
            f"{ratio:.2f} times the thrust the mixer asks of it",
            "design the mixer with --normalised (USE_MOTOR_PARAM = 0: the mixer accounts for "
            "each rotor's motor and propeller), or fit that rotor with the shared motor and "
            "propeller",
            ["USE_MOTOR_PARAM", *(mixer_param("PRI", r, rotor.output) for r in range(6))],
            lines=ctx.lines,
        )


def _same_model(a: object, b: object) -> bool:
    """Two motors or propellers equal within :data:`PARAM_TOLERANCE` field by field."""
    if type(a) is not type(b):
        return False
    fields = getattr(a, "__dataclass_fields__", {})
    for name in fields:
        xs, ys = getattr(a, name), getattr(b, name)
        if xs is None or ys is None:  # optional fields (a propeller's polynomials)
            if xs is not ys:
                return False
            continue
        pairs = zip(xs, ys, strict=True) if isinstance(xs, tuple) else [(xs, ys)]
        for x, y in pairs:
            if abs(float(x) - float(y)) > PARAM_TOLERANCE * max(abs(float(y)), 1e-9):
                return False
    return True


#: The rule a finding of :func:`airframe_rules` becomes when it is about the secondary mixer.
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
