"""How the primary mixer and an airframe's gains are compared (for
:mod:`flightmix.check._rules_airframe`):
each wrench row (Fx..Qz) of the board's mixer and of the gains the airframe needs is brought to
actuator-normalised units (REV_* applied, a physical mixer's motor columns divided by the
full-scale Omega_max^2) and divided by a typical entry, and entries then compare within
:data:`TOLERANCE`. :class:`Comparison` holds the two sides of one comparison."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.check._airframes import ExpectedAirframe
from flightmix.check._context import Context, motor_speed
from flightmix.firmware import OutputType
from flightmix.model import RotorModel

__all__ = [
    "KIND_TYPE",
    "REV",
    "SIGN_RULE",
    "TOLERANCE",
    "Comparison",
    "applies_rev",
    "compared",
    "near",
    "normalise",
    "row_scales",
]

#: Row-normalised gains closer than this (relative above 1) count as equal.
TOLERANCE = 0.25

REV = {3: "REV_AILERON", 4: "REV_ELEVATOR", 5: "REV_RUDDER"}
SIGN_RULE = {3: "airframe-roll-sign", 4: "airframe-pitch-sign", 5: "airframe-spin-reversed"}
KIND_TYPE = {"motor": OutputType.MOTOR, "servo": OutputType.SERVO}


def applies_rev(ctx: Context) -> bool:
    """REV_* count only against an airframe file (its surfaces' torque signs say how each servo
    is mounted); a canned layout says nothing about servo directions."""
    air = ctx.airframe
    return ctx.fixed_wing_flag and air is not None and air.airframe is not None


def board_rows(ctx: Context) -> NDArray[np.float64]:
    """The primary's rows Fx..Qz as they act: REV_* negate Qx/Qy/Qz on the fixed-wing path."""
    m = np.array(ctx.primary[:6], dtype=np.float64)
    if applies_rev(ctx):
        for row, name in REV.items():
            if ctx.params.int_value(name):
                m[row] = -m[row]
    return m


def motor_full_scale(ctx: Context, air: ExpectedAirframe) -> float | None:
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


def column_scales(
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
    full = motor_full_scale(ctx, air)
    if full is None:
        return board, expected
    for b in range(n):
        if ctx.types[b] == OutputType.MOTOR:
            board[b] = full
        a = air.actuator_at(b)
        if air.airframe is not None and a is not None and a.kind == "motor":
            expected[b] = full  # a canned layout's table is in throttle units already
    return board, expected


def row_scales(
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


def normalise(m: NDArray[np.float64], scale: NDArray[np.float64]) -> NDArray[np.float64]:
    safe = np.where(scale > 0, scale, 1.0)
    return m / safe[:, None]


def near(a: NDArray[np.float64] | float, b: NDArray[np.float64] | float) -> bool:
    """Row-normalised gains ``a`` close to ``b``: within :data:`TOLERANCE` x max(1, |b|)."""
    diff = np.abs(np.asarray(a) - np.asarray(b))
    return bool(np.all(diff <= TOLERANCE * np.maximum(1.0, np.abs(np.asarray(b)))))


@dataclass(frozen=True)
class Comparison:
    """The board's primary mixer against the gains an airframe needs, row-normalised.

    Attributes
    ----------
    p
        The board's rows Fx..Qz as they act, in actuator-normalised units.
    x, y
        ``p`` and the airframe's gains, each row divided by its typical entry (``x`` is negated
        row by row as whole-row sign flips are reported).
    scale
        What a normalised entry (row, column) is in the board's units.
    rows
        The wrench rows compared (those the airframe uses).
    board_outs
        The board's motor and servo outputs.
    air_cols
        What each column of the airframe's gains was divided by.
    """

    p: NDArray[np.float64]
    x: NDArray[np.float64]
    y: NDArray[np.float64]
    scale: NDArray[np.float64]
    rows: list[int]
    board_outs: list[int]
    air_cols: NDArray[np.float64]

    def close(self, b: int, c: int) -> bool:
        """Board output ``b`` mixed like the airframe's output ``c`` (on the compared rows)."""
        return near(self.x[self.rows, b], self.y[self.rows, c])


def compared(ctx: Context, air: ExpectedAirframe) -> Comparison:
    """The primary mixer of ``ctx`` against the gains ``air`` needs."""
    board_outs = sorted(ctx.motors + ctx.servos)
    air_outs = sorted(a.output for a in air.actuators if ctx.board.has_output(a.output))
    board_cols, air_cols = column_scales(ctx, air)
    p = board_rows(ctx) / board_cols[None, :]
    gains = air.gains_for(ctx.physical) / air_cols[None, :]
    x_scale = row_scales(p, gains, board_outs)
    x = normalise(p, x_scale)
    y = normalise(gains, row_scales(gains, gains, air_outs))
    # What a normalised entry (row r, column b) is in the board's units.
    scale = x_scale[:, None] * board_cols[None, :]
    big = float(np.abs(gains).max()) if gains.size else 0.0
    rows = [
        r for r in range(6)
        if x_scale[r] > 0 and (np.abs(gains[r]).max() > 1e-9 * big or r in (2, 3, 4, 5))
    ]  # fmt: skip
    return Comparison(p, x, y, scale, rows, board_outs, air_cols)
