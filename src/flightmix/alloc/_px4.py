"""``px4``: PX4's sequential desaturation, with its three ``MC_AIRMODE`` variants.

Follows PX4-Autopilot main as of 2026-03 (:data:`PX4_VERSION`):
``src/lib/control_allocation/ControlAllocation/ControlAllocationSequentialDesaturation.cpp``
with the mix normalisation of ``ControlAllocationPseudoInverse.cpp``
(``updateControlAllocationMatrixScale`` / ``normalizeControlAllocationMatrix``, ``normalize_rpy``
on, as PX4 sets it for multirotors). Our own code, checked against 216 cases computed by
PX4's own allocation code (``tests/data/px4_alloc_examples.jsonl``: six frames, two of them
asymmetric, the three airmodes; every actuator within 1e-5).

The mix. ``P`` is the pseudo-inverse of the ``Fz, Qx, Qy, Qz`` rows (:func:`pinv_mixer`, columns
thrust, roll, pitch, yaw). PX4 normalises its columns (:func:`normalised_mix`): roll and pitch
together by the larger of their root-mean-square-per-half-the-used-actuators, yaw by its
column maximum, thrust by the mean of its non-zero magnitudes; then every normalised entry under
1e-3 in magnitude is dropped. The wanted wrench is taken in the same normalised units, so the
mix itself delivers the same wrench as ``P``; the normalisation decides which actuators take
part in a desaturation and which tiny entries vanish. (The 1e-3 tests on the raw mix are in
``B``'s units, as PX4's are in its own: N and N m at full command.)

A *desaturation* along a vector ``v`` (a normalised column: the thrust, roll, pitch or yaw
direction) adds ``k v`` with the gain ``k = k_min + k_max`` over the saturated actuators, where
each saturated actuator whose entry is at least :data:`MIN_ENTRY` (0.2) in magnitude asks for
``(bound - u_i) / v_i`` (the most negative and most positive of those requests are summed, both
start at 0); then once more with half the gain computed afresh (for saturation on both sides).
With ``increase_only`` the desaturation is skipped when the *first* gain is negative; the half
step that follows a positive first gain is applied whatever its sign, as PX4 does. Along the
thrust column (negative entries: thrust is along -z) a positive gain reduces the thrust.

- ``MC_AIRMODE = 0`` (disabled): mix thrust, roll and pitch; desaturate along thrust (increase
  only, i.e. thrust reduced), then along roll, then along pitch; then add yaw (below).
- ``MC_AIRMODE = 1`` (roll/pitch): mix thrust, roll and pitch; desaturate along thrust (both
  ways: the thrust may rise to keep roll and pitch); then add yaw.
- ``MC_AIRMODE = 2`` (roll/pitch/yaw): mix everything; desaturate along thrust, then along yaw.
- Adding yaw: add the yaw mix, desaturate along yaw with the upper bounds raised by 15 % of the
  range (some yaw at full thrust), then along thrust (increase only).

The result is clipped to the bounds. When the mix is inside the bounds, every gain is 0 and the
wanted wrench is delivered exactly (up to the dropped entries under 1e-3).

One kernel computes all of it for one command (:func:`flightmix.alloc._kernels.px4_one`); a
batch runs that kernel for each row (:func:`~flightmix.alloc._kernels.px4_batch`), so one
command and a batch give the same bits. The two rules PX4 changed over the years (which
entries take part, whether a negative half step is applied) are arguments of the kernel
(:class:`DesaturationRules`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.alloc._base import Allocation, AllocationError, Allocator, pinv_mixer
from flightmix.alloc._kernels import px4_batch, px4_one

Array = NDArray[np.float64]

#: The PX4 code this strategy follows.
PX4_VERSION = "PX4-Autopilot main, 2026-03 (ControlAllocationSequentialDesaturation)"
#: Yaw may use this fraction of the range above the upper bound before it is desaturated
#: (PX4's ``MINIMUM_YAW_MARGIN``).
YAW_MARGIN = 0.15
#: An actuator takes part in a desaturation only when its normalised entry is at least this
#: in magnitude (PX4 since 2021; it was FLT_EPSILON before).
MIN_ENTRY = 0.2
#: Normalised mix entries under this magnitude are set to 0 (and the raw-mix entry count of
#: the roll/pitch scale uses the same threshold).
DROP_ENTRY = 1e-3
#: float32 epsilon, PX4's FLT_EPSILON.
FLT_EPSILON = float(np.finfo(np.float32).eps)


def normalised_mix(p: Array, *, normalize_rpy: bool = True) -> tuple[Array, Array]:
    """PX4's normalisation of the mix ``p`` (n, 4), columns thrust, roll, pitch, yaw.

    ``normalize_rpy`` is PX4's flag, on for multirotors (ActuatorEffectivenessMultirotor); off,
    roll, pitch and yaw keep scale 1 (as in PX4's own unit tests of the allocator).

    Returns
    -------
    mix : (n, 4)
        ``p`` with each column divided by its scale, entries under :data:`DROP_ENTRY` set to 0.
    scale : (4,)
        The scale of each column (1 where PX4 does not divide: a scale under FLT_EPSILON).
        The normalised control is ``scale * wanted``, so ``mix @ (scale * w)`` is the mix of
        the physical wrench ``w``.
    """
    p = np.asarray(p, dtype=np.float64)

    def rp_scale(col: Array) -> float:
        used = int(np.count_nonzero(np.abs(col) > DROP_ENTRY))
        return float(np.sqrt(np.sum(col * col) / (used / 2.0))) if used else 1.0

    if normalize_rpy:
        rp = max(rp_scale(p[:, 1]), rp_scale(p[:, 2]))
        yaw = float(p[:, 3].max(initial=0.0))
    else:
        rp = yaw = 1.0
    mag = np.abs(p[:, 0])
    used = int(np.count_nonzero(mag > FLT_EPSILON))
    thrust = float(mag.sum()) / used if used else 1.0
    scale = np.array([thrust, rp, rp, yaw])
    scale[scale <= FLT_EPSILON] = 1.0
    mix = p / scale
    mix[np.abs(mix) < DROP_ENTRY] = 0.0
    return mix, scale


@dataclass(frozen=True)
class DesaturationRules:
    """The two rules of a desaturation that PX4 changed over the years (the kernel's rule
    arguments, :func:`flightmix.alloc._kernels.px4_one`).

    Attributes
    ----------
    min_entry
        The smallest normalised entry (magnitude, unitless) with which an actuator takes part
        in a desaturation: PX4's 0.2 (:data:`MIN_ENTRY`); PX4 before 2021 used FLT_EPSILON.
    clamp_half_step
        Whether the half step of an increase-only desaturation is skipped when its gain is
        negative: PX4 applies it whatever its sign (False); flightmix's old rule clamped it.
    """

    min_entry: float = MIN_ENTRY
    clamp_half_step: bool = False


#: The rules of PX4-Autopilot main (:data:`PX4_VERSION`).
PX4_RULES = DesaturationRules()


class PX4Allocator(Allocator):
    """PX4 sequential desaturation as PX4-Autopilot main (2026-03) computes it (see the module
    docstring).

    Parameters
    ----------
    effectiveness, lower, upper
        As for every allocator.
    airmode
        ``MC_AIRMODE``: 0 disabled, 1 roll/pitch, 2 roll/pitch/yaw.
    normalize_rpy
        PX4's roll/pitch/yaw normalisation of the mix (default on, as PX4 sets it for
        multirotors; off as in PX4's own allocator unit tests). Thrust is normalised either way.
    rules
        The desaturation rules (default :data:`PX4_RULES`, PX4's own; others reproduce older
        rules, to show what each rule changes).
    """

    name = "px4"

    def __init__(
        self,
        effectiveness: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        airmode: int = 0,
        normalize_rpy: bool = True,
        rules: DesaturationRules = PX4_RULES,
    ) -> None:
        super().__init__(effectiveness, lower, upper)
        if airmode not in (0, 1, 2):
            raise AllocationError(f"px4: MC_AIRMODE is 0, 1 or 2, got {airmode!r}")
        self.airmode = airmode
        self.normalize_rpy = bool(normalize_rpy)
        if not isinstance(rules, DesaturationRules):
            raise AllocationError(f"px4: rules are a DesaturationRules, got {rules!r}")
        self.rules = rules
        p = pinv_mixer(self._w, self.lower, self.upper)
        mix, scale = normalised_mix(p, normalize_rpy=self.normalize_rpy)
        mix.setflags(write=False)
        scale.setflags(write=False)
        self._mix = mix
        self._scale = scale
        self._mix_t = np.ascontiguousarray(mix.T)  # the kernel's layout: one row per column

    @property
    def mix(self) -> Array:
        """PX4's normalised mix (n, 4), columns thrust, roll, pitch, yaw (read-only)."""
        return self._mix

    @property
    def scale(self) -> Array:
        """The normalisation scale (4,): the normalised control is ``scale * wanted``."""
        return self._scale

    def _commands(self, wanted4: Array) -> Array:
        """Every row through the compiled loop (:func:`flightmix.alloc._kernels.px4_batch`:
        the kernel of :func:`~flightmix.alloc._kernels.px4_one` per row)."""
        r = self.rules
        return px4_batch(wanted4, self._scale, self._mix_t, self._lo, self._hi, self.airmode,
                         YAW_MARGIN, r.min_entry, r.clamp_half_step)  # fmt: skip

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """One command through the compiled loop (:func:`flightmix.alloc._kernels.px4_one`),
        the kernel of the batch."""
        w = np.asarray(wanted, dtype=np.float64).ravel()
        if w.shape[0] not in (4, self._b.shape[0]) or not np.all(np.isfinite(w)):
            raise AllocationError(
                f"wanted: expected {self._b.shape[0]} or 4 finite values, got {w.tolist()}"
            )
        r = self.rules
        u = px4_one(np.ascontiguousarray(w[-4:]), self._scale, self._mix_t, self._lo, self._hi,
                    self.airmode, YAW_MARGIN, r.min_entry, r.clamp_half_step)  # fmt: skip
        return Allocation(u, self._b @ u)
