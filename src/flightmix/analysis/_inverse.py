"""Mixers the firmware can run: other right inverses of the effectiveness, failed motors, and
the reduced-attitude mixer that gives up yaw.

ROSflight runs a fixed matrix ``M`` (actuators per ``Fz, Qx, Qy, Qz``) and delivers a command
exactly when ``lower <= M w <= upper`` (no saturation scaling or clamping involved). Every right
inverse ``M = pinv(W) + N Z`` (``N`` a basis of the null space of ``W``, ``Z`` free) delivers
``W M w = w``; they differ in *which* commands stay inside the bounds. The pseudo-inverse is
one choice; :func:`max_authority_inverse` searches ``Z`` for the one whose exactly delivered
torque region at the hover collective has the largest volume (exact polytope volumes,
:func:`flightmix.analysis._attainable.linear_region`; a seeded (1+1) evolution strategy with
step-size adaptation, started at the pseudo-inverse and keeping only improvements, so it never
does worse and gives the same matrix every run). A quad has no null space: its inverse is
unique. Measured (canned hex X, bounds [0.1, 1]): at 30 % thrust 23.3 % -> 25.2 % of the
attainable torque set (x 1.08); at 70 % and for the Y6 no better inverse was found.

:func:`degraded_inverse` is the pseudo-inverse of the surviving motors' columns (failed columns
0), optionally of the ``Fz, Qx, Qy`` rows only (``give_up=("Qz",)``): the vehicle then keeps
thrust, roll and pitch and lets yaw spin (Du, Quan, Cai, "Controllability analysis and degraded
control for a class of hexacopters subject to rotor failures", J. Intell. Robot. Syst., 2015).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.alloc import pinv_mixer
from flightmix.analysis._attainable import (
    linear_region,
    polytope_vertices,
    polytope_volume,
    torque_slice,
    zonotope_halfspaces,
)
from flightmix.errors import AllocationError
from flightmix.model import rank

Array = NDArray[np.float64]
ROWS: tuple[str, ...] = ("Fz", "Qx", "Qy", "Qz")


def linear_volume(mixer: Array, lower: Array, upper: Array, fz: float) -> float:
    """Volume of the torques ``mixer`` (n, 4) delivers exactly at ``Fz = fz``."""
    return polytope_volume(polytope_vertices(linear_region(mixer, lower, upper, fz)))


@dataclass(frozen=True, eq=False)
class InverseResult:
    """A mixer (n, 4) and how much of the attainable torque set at ``fz`` it delivers.

    ``pinv_fraction`` and ``fraction`` are exact volume ratios (pseudo-inverse, this mixer).
    """

    mixer: Array
    fz: float
    pinv_fraction: float
    fraction: float

    @property
    def gain(self) -> float:
        """``fraction / pinv_fraction`` (1 when there is nothing to gain)."""
        return self.fraction / self.pinv_fraction if self.pinv_fraction > 0 else 1.0


def max_authority_inverse(
    w4: Array, lower: Array, upper: Array, fz: float, *, max_evaluations: int = 300
) -> InverseResult:
    """The right inverse of ``w4`` (4, n) with the largest exactly delivered torque region at
    ``fz`` (see the module docstring). Stopped actuators (``lower == upper``) get zero rows.

    Raises
    ------
    AllocationError
        ``w4`` (on the working actuators) does not have rank 4.
    """
    from scipy.linalg import null_space

    live = upper - lower > 0
    if rank(w4[:, live]) < 4:
        raise AllocationError("the working actuators do not control all of Fz, Qx, Qy, Qz")
    p0 = pinv_mixer(w4, lower, upper)
    h = zonotope_halfspaces(w4[:, live], lower[live], upper[live])
    total = torque_slice(h, fz).volume
    base = linear_volume(p0, lower, upper, fz)
    null = null_space(w4[:, live])
    if null.shape[1] == 0 or total <= 0:
        f = base / total if total > 0 else 0.0
        return InverseResult(p0, fz, f, f)
    k = null.shape[1]
    scale = float(np.abs(p0[live]).max())

    def mixer_of(z: Array) -> Array:
        m = p0.copy()
        m[live] += null @ (scale * z.reshape(k, 4))
        return m

    rng = np.random.default_rng(9)
    z = np.zeros(k * 4)
    vol = base
    sigma = 0.05
    for _ in range(max_evaluations):
        trial = z + sigma * rng.standard_normal(z.shape)
        v = linear_volume(mixer_of(trial), lower, upper, fz)
        if v > vol:
            z, vol = trial, v
            sigma *= 1.5
        else:
            sigma *= 0.9
        if sigma < 1e-4:
            break
    best = mixer_of(z) if vol > base else p0
    return InverseResult(best, fz, base / total, max(vol, base) / total)


def degraded_inverse(
    w4: Array, lower: Array, upper: Array, *, failed: Sequence[int] = (),
    give_up: Sequence[str] = (),
) -> Array:  # fmt: skip
    """Pseudo-inverse (n, 4) of the surviving columns of ``w4``, on the rows not given up
    (their mixer columns are 0). ``failed`` are column indices.

    Raises
    ------
    AllocationError
        An unknown axis, or the survivors cannot control the rows kept (names the lost axes).
    """
    for name in give_up:
        if name not in ROWS[1:]:
            raise AllocationError(f"--give-up: expected one of Qx, Qy, Qz, got {name!r}")
    keep = [k for k, name in enumerate(ROWS) if name not in give_up]
    lo = np.array(lower, dtype=np.float64)
    hi = np.array(upper, dtype=np.float64)
    for f in failed:
        lo[f] = hi[f] = 0.0
    live = hi - lo > 0
    sub = w4[keep][:, live]
    if rank(sub) < len(keep):
        raise AllocationError(
            "the working motors cannot control "
            + ", ".join(ROWS[k] for k in keep)
            + " independently"
            + ("" if give_up else "; try --give-up Qz (keep thrust, roll and pitch)")
        )
    m = np.zeros((w4.shape[1], 4))
    m[:, keep] = pinv_mixer(w4[keep], lo, hi)
    return m
