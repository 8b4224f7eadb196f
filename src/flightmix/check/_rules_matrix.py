"""Rules about the health of the applied mixing matrix: finite values, authority on each axis,
rank and conditioning, motors without effect or duplicated, lopsided and unbalanced gains, and
the firmware's output-above-2 warning at hover.

They look at the primary (what the RC safety pilot flies), and at a custom secondary when it is a
wrench mixer (its Fz, Qx, Qy, Qz rows all drive motors: not, say, an identity matrix passing
motor commands through).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.check._context import Context, input_label
from flightmix.check._findings import Finding, make
from flightmix.firmware import CUSTOM_MIXER_ID, OUTPUT_WARNING_LEVEL
from flightmix.params import mixer_param

#: Condition number (rows normalised) above which axes count as nearly dependent.
CONDITION_LIMIT = 10.0
#: Relative singular value below which axes count as dependent.
RANK_TOLERANCE = 1e-6
#: Positive and negative torque gains differing by more than this factor are lopsided.
LOPSIDED_RATIO = 1.25
#: Drag-torque imbalance at hover (fraction of the rotors' total) above which yaw is not cancelled.
YAW_IMBALANCE = 0.05

_DIRECTION = {3: ("right", "left"), 4: ("nose-up", "nose-down"), 5: ("nose-right", "nose-left")}


@dataclass(frozen=True)
class Subject:
    """One applied matrix to check: ``which`` for messages, the parameter prefix, the matrix."""

    which: str
    prefix: Literal["PRI", "SEC"]
    matrix: NDArray[np.float64]


def subjects(ctx: Context) -> list[Subject]:
    """The primary, and a custom secondary that is a wrench mixer."""
    if ctx.mixer is None or ctx.kind == "esc_calibration":
        return []
    out = [Subject("primary", "PRI", ctx.primary)]
    s = ctx.secondary
    if (
        ctx.secondary_id == CUSTOM_MIXER_ID
        and s is not None
        and ctx.motors
        and all(np.any(s[row, ctx.motors] != 0) for row in (2, 3, 4, 5))
    ):
        out.append(Subject("secondary", "SEC", s))
    return out


def required_axes(ctx: Context) -> list[int]:
    """The wrench inputs the vehicle needs: Fz, Qx, Qy, Qz on a multirotor; the throttle,
    Qx and Qy on a fixed wing (many have no rudder); none otherwise."""
    if ctx.kind == "fixed_wing":
        return [0, 3, 4]
    if ctx.kind == "multirotor":
        return [2, 3, 4, 5]
    return []


def _actuators_for(ctx: Context, row: int) -> list[int]:
    """Outputs that can serve ``row``: motors for forces, motors and servos for torques."""
    if row < 3:
        return ctx.motors
    return sorted(ctx.motors + ctx.servos)


def _names(prefix: Literal["PRI", "SEC"], row: int, outputs: Sequence[int]) -> list[str]:
    return [mixer_param(prefix, row, b) for b in outputs]


def not_finite(ctx: Context) -> Iterator[Finding]:
    """``matrix-not-finite`` for the applied matrices (the file scan reports the entries)."""
    for sub in subjects(ctx):
        bad = np.argwhere(~np.isfinite(sub.matrix))
        if bad.size:
            names = [mixer_param(sub.prefix, int(a), int(b)) for a, b in bad]
            yield make(
                "matrix-not-finite",
                f"the {sub.which} matrix holds {len(names)} non-finite entries: every output they "
                "feed is NaN",
                "give finite gains",
                names,
                lines=ctx.lines,
            )


def authority(ctx: Context) -> Iterator[Finding]:
    """``axis-no-authority``, ``motor-no-effect``, ``motor-duplicate``."""
    lines = ctx.lines
    for sub in subjects(ctx):
        m = sub.matrix
        if not np.all(np.isfinite(m)):
            continue
        for row in required_axes(ctx):
            outs = _actuators_for(ctx, row)
            if outs and not np.any(m[row, outs] != 0):
                yield make(
                    "axis-no-authority",
                    f"no output of the {sub.which} mixer responds to {input_label(row)}: the "
                    "vehicle cannot be controlled on that axis",
                    f"fill row {row} ({sub.prefix}_MIXER_{row}_b) for the "
                    f"{'motor' if row < 3 else 'motor and servo'} outputs",
                    _names(sub.prefix, row, outs),
                    lines=lines,
                )
        for b in ctx.motors:
            if not np.any(m[:6, b] != 0):
                yield make(
                    "motor-no-effect",
                    f"motor output {b} is driven by no wrench input of the {sub.which} mixer "
                    "(column all zero in rows Fx..Qz): it only ever sits at idle",
                    f"fill column {b} ({sub.prefix}_MIXER_a_{b}), or set "
                    f"PRI_MIXER_OUT_{b} = 0 if nothing is connected",
                    [f"PRI_MIXER_OUT_{b}", *(mixer_param(sub.prefix, a, b) for a in range(6))],
                    lines=lines,
                )
        motors = [b for b in ctx.motors if np.any(m[:6, b] != 0)]
        grouped: set[int] = set()
        for i, b in enumerate(motors):
            if b in grouped:
                continue
            same = [b]
            for c in motors[i + 1 :]:
                scale = max(float(np.abs(m[:6, [b, c]]).max()), 1e-30)
                if np.all(np.abs(m[:6, b] - m[:6, c]) <= 1e-6 * scale):
                    same.append(c)
            if len(same) < 2:
                continue
            grouped.update(same)
            listed = ", ".join(map(str, same[:-1])) + f" and {same[-1]}"
            yield make(
                "motor-duplicate",
                f"motor outputs {listed} have identical columns in the {sub.which} mixer: they "
                "always do the same thing, so the mixer cannot roll, pitch or yaw with them "
                "apart (a copied column?)",
                f"give each its own gains ({', '.join(f'{sub.prefix}_MIXER_a_{x}' for x in same)})",
                [mixer_param(sub.prefix, a, x) for x in same for a in range(6)],
                lines=lines,
            )


def conditioning(ctx: Context) -> Iterator[Finding]:
    """``matrix-rank``, ``matrix-condition`` (rows normalised to unit length, so that throttle
    units, newtons and newton-metres compare)."""
    lines = ctx.lines
    for sub in subjects(ctx):
        m = sub.matrix
        outs = sorted(ctx.motors + ctx.servos)
        if not outs or not np.all(np.isfinite(m)):
            continue
        rows = [r for r in required_axes(ctx) if np.any(m[r, outs] != 0)]
        if len(rows) < 2:
            continue
        sub_m = m[np.ix_(rows, outs)]
        sub_m = sub_m / np.linalg.norm(sub_m, axis=1, keepdims=True)
        u, s, _ = np.linalg.svd(sub_m, full_matrices=True)
        s_max = float(s[0])
        s_min = float(s[-1]) if len(s) == len(rows) else 0.0
        params = [mixer_param(sub.prefix, r, b) for r in rows for b in outs]
        if s_min <= RANK_TOLERANCE * s_max:
            combo = u[:, -1]
            involved = [rows[k] for k in range(len(rows)) if abs(combo[k]) > 0.2] or rows
            yield make(
                "matrix-rank",
                f"in the {sub.which} mixer, {' and '.join(input_label(r) for r in involved)} drive "
                "the outputs in dependent patterns: commanding one commands the others, and the "
                f"controller cannot separate them (rank {int(np.sum(s > RANK_TOLERANCE * s_max))} "
                f"of {len(rows)})",
                "rebuild the matrix from the airframe geometry (pseudo-inverse of its "
                "effectiveness) or use the canned mixer of the layout",
                params,
                lines=lines,
            )
            continue
        cond = s_max / s_min
        if cond > CONDITION_LIMIT:
            yield make(
                "matrix-condition",
                f"the {sub.which} mixer's axes are nearly dependent (condition number {cond:.3g} "
                f"with rows normalised, above {CONDITION_LIMIT:g}): small errors in one axis "
                "leak into the others",
                "check the rows against the airframe geometry",
                params,
                lines=lines,
            )


def lopsided(ctx: Context) -> Iterator[Finding]:
    """``authority-lopsided``: per torque axis, the motors' positive and negative gains."""
    if not ctx.multirotor:
        return
    lines = ctx.lines
    for sub in subjects(ctx):
        m = sub.matrix
        if not np.all(np.isfinite(m)):
            continue
        for row in (3, 4, 5):
            g = m[row, ctx.motors]
            pos = float(g[g > 0].sum())
            neg = float(-g[g < 0].sum())
            if pos == 0.0 and neg == 0.0:
                continue
            hi, lo = max(pos, neg), min(pos, neg)
            if lo > 0 and hi / lo <= LOPSIDED_RATIO:
                continue
            strong, weak = _DIRECTION[row] if pos >= neg else _DIRECTION[row][::-1]
            how = f"{hi / lo:.2g}x" if lo > 0 else "only"
            yield make(
                "authority-lopsided",
                f"{input_label(row)} in the {sub.which} mixer: the motors' positive gains sum to "
                f"{pos:.3g} and the negative ones to {neg:.3g}, so {strong} is {how} "
                f"{'as strong as ' + weak if lo > 0 else 'possible, not ' + weak}, and the "
                "command changes the total thrust",
                f"check row {row} ({sub.prefix}_MIXER_{row}_b): its motor gains should sum to 0",
                _names(sub.prefix, row, ctx.motors),
                lines=lines,
            )


def yaw_balance(ctx: Context) -> Iterator[Finding]:
    """``yaw-not-cancelled``: the rotors' drag torques at hover, spins taken from the yaw row."""
    hover = ctx.hover
    if hover is None or not ctx.multirotor:
        return
    m = ctx.primary
    motors = ctx.motors
    qz = m[5, motors]
    if not np.any(qz != 0):
        return
    spin = np.sign(qz)
    level = np.clip(hover.dot[motors], 0.0, None)
    # Drag torque goes with Omega^2: the dot product itself for a physical mixer, about the
    # square of the throttle for a normalised one.
    torque = level if ctx.physical else level**2
    keep = spin != 0
    total = float(torque[keep].sum())
    if total <= 0:
        return
    ccw = float(torque[keep & (spin > 0)].sum())
    imbalance = abs(2.0 * ccw - total) / total
    if imbalance <= YAW_IMBALANCE:
        return
    ccw_out = [b for b, s in zip(motors, spin, strict=True) if s > 0]
    cw_out = [b for b, s in zip(motors, spin, strict=True) if s < 0]
    yield make(
        "yaw-not-cancelled",
        f"at {hover.describe(ctx.physical)} the counter-clockwise rotors (by the yaw row: outputs "
        f"{', '.join(map(str, ccw_out)) or 'none'}) make {100 * ccw / total:.0f}% of the drag "
        f"torque and the clockwise ones ({', '.join(map(str, cw_out)) or 'none'}) "
        f"{100 * (total - ccw) / total:.0f}%: the vehicle yaws unless the yaw loop holds it",
        "check the signs of row 5 (PRI_MIXER_5_b: +1 CCW, -1 CW seen from above) and the Fz row",
        [*_names("PRI", 5, motors), *_names("PRI", 2, motors)],
        lines=ctx.lines,
    )


def hover_output(ctx: Context) -> Iterator[Finding]:
    """``hover-output-above-2``."""
    hover = ctx.hover
    if hover is None or hover.max_output <= OUTPUT_WARNING_LEVEL:
        return
    peak = int(np.argmax(np.abs(hover.dot[ctx.motors]))) if ctx.motors else 0
    yield make(
        "hover-output-above-2",
        f"at {hover.describe(ctx.physical)} the largest motor output is {hover.max_output:.4g} "
        f"before scaling (output {ctx.motors[peak] if ctx.motors else '?'}): the firmware prints "
        f"'Output from mixer is {hover.max_output:.4g}! Check mixer' and scales every motor down",
        "scale the mixer (or fix USE_MOTOR_PARAM and the motor parameters) so that hover "
        "outputs stay below 1",
        _names("PRI", ctx.throttle_axis, ctx.motors),
        lines=ctx.lines,
    )
