"""``ardupilot``: ArduCopter's matrix mixer, attitude before thrust, with yaw headroom.

Written from ArduPilot's ``AP_MotorsMatrix::output_armed_stabilizing`` and
``AC_AttitudeControl_Multi::get_throttle_avg_max`` (ArduPilot/ardupilot
``libraries/AP_Motors/AP_MotorsMatrix.cpp``, ``libraries/AC_AttitudeControl/
AC_AttitudeControl_Multi.cpp``, and the Copter documentation of ``MOT_YAW_HEADROOM`` and
``ATC_THR_MIX_MAX``). Our own code, in the normalised form of :mod:`flightmix.alloc._collective`
(``s = s0 + T v + mix``, ArduPilot's ``throttle + factor * input`` for a symmetric frame):

0. The throttle is clamped to ArduPilot's ``[0, 1]``: ``T`` to the collectives ``T(0)``,
   ``T(1)`` at which every motor sits at the bottom / top of its range (exact for a symmetric
   frame, least squares otherwise). A downward demand (``Fz > 0``, NED) is throttle 0.
1. Roll and pitch are mixed. The collective that gives attitude the most room is
   ``best = min(half throttle, throttle_avg_max)``; yaw is allowed as much as every motor has
   room for at ``best`` (above for motors yaw pushes up, below for the others), at most the
   whole yaw input (``yaw_allowed`` starts at 1: the busiest motor moved by half its range) but
   never less than ``MOT_YAW_HEADROOM`` (per mille of the yaw input, a motor moving by
   ``headroom / 2000`` of its range), and the yaw command is clamped to that.
2. Yaw is added. If the mix does not fit in the range at any collective, it is scaled down
   until it just fits; it is also scaled so that its lowest motor fits with the collective at
   most ``throttle_avg_max`` (ArduPilot raises the thrust above the pilot's only that far).
3. The collective is the (clamped) wanted one, raised to the lowest that fits (attitude first)
   and lowered to the highest that fits; when the mix had to be scaled, it is the lowest that
   fits.

``throttle_avg_max`` is ArduPilot's throttle-attitude mix of the clamped throttle: ``max(T,
(1 - mix) T + mix T_hover)`` with ``ATC_THR_MIX_MAX = 0.5`` and the hover collective given
(default: the collective at mid-range; ArduPilot's own default ``MOT_THST_HOVER`` is 0.35),
kept at most ``T(1)``.

Input domain. ArduPilot's inputs are a throttle in ``[0, 1]`` and roll, pitch, yaw in
``[-1, 1]`` (1: the busiest motor moved by half its range). A wanted ``Fz`` outside the
throttle range is clamped as ArduPilot clamps it (so ``Fz > 0`` and a thrust beyond full are
not delivered), and so is a yaw beyond the whole yaw input; roll and pitch beyond it are mixed
(and scaled to fit) as ArduPilot mixes them. Inside that domain the wanted wrench is
delivered exactly whenever its pseudo-inverse mix is inside the bounds (then nothing is
clamped, scaled or moved).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.alloc._base import Allocation, AllocationError, Allocator
from flightmix.alloc._collective import Collective
from flightmix.alloc._kernels import ardupilot_batch, ardupilot_one

Array = NDArray[np.float64]


class ArduPilotAllocator(Allocator):
    """ArduCopter thrust/attitude priority with yaw headroom (see the module docstring).

    Parameters
    ----------
    effectiveness, lower, upper
        As for every allocator.
    yaw_headroom
        ``MOT_YAW_HEADROOM`` (per mille, default 200).
    thr_mix
        ``ATC_THR_MIX_MAX`` (default 0.5).
    hover_fz
        The hover ``Fz`` (default: the collective with the motors at mid-range).
    """

    name = "ardupilot"

    def __init__(
        self,
        effectiveness: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        yaw_headroom: float = 200.0,
        thr_mix: float = 0.5,
        hover_fz: float | None = None,
    ) -> None:
        super().__init__(effectiveness, lower, upper)
        self._c = Collective.of(self._w, self.lower, self.upper)
        self._lo_live = self._lo[self._c.live]
        self._span_live = (self._hi - self._lo)[self._c.live]
        self.yaw_headroom = float(yaw_headroom)
        self.thr_mix = float(thr_mix)
        half = self._c.half_throttle()
        self._hover_t = half if hover_fz is None else -float(hover_fz)
        self._half_t = half
        # ArduPilot's throttle 0 and 1 (every motor at the bottom / top of its range) as
        # collectives: exact for a symmetric frame, least squares otherwise (as half_throttle)
        c = self._c
        vv = float(np.dot(c.v, c.v))
        self._t_min = float(np.dot(-c.s0, c.v)) / vv
        self._t_max = float(np.dot(1.0 - c.s0, c.v)) / vv
        yaw = self._c.torque[:, 2]
        peak = float(np.abs(yaw).max(initial=0.0))
        # ArduPilot's yaw factors peak at 0.5 per unit input: headroom/1000 input moves the
        # busiest motor by headroom/2000 of its range.
        self._yaw_min = (self.yaw_headroom / 2000.0) / peak if peak > 0 else 0.0
        # ArduPilot's yaw_allowed starts at 1.0 (the whole yaw input, 0.5 of the range on the
        # busiest motor): a larger demand is clamped to that before the per-motor room
        self._yaw_max = 0.5 / peak if peak > 0 else np.inf

    def _commands(self, wanted4: Array) -> Array:
        """Every row through the compiled loop (:func:`flightmix.alloc._kernels.
        ardupilot_batch`: :func:`~flightmix.alloc._kernels.ardupilot_one` per row)."""
        c = self._c
        s = ardupilot_batch(wanted4, c.s0, c.v, c.torque, self.thr_mix, self._hover_t,
                            self._half_t, self._yaw_min, self._yaw_max, self._t_min,
                            self._t_max)  # fmt: skip
        return c.actuators(s, self._lo, self._hi)

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """One command through the compiled loop (:func:`flightmix.alloc._kernels.
        ardupilot_one`), the kernel of the batch."""
        w = np.asarray(wanted, dtype=np.float64).ravel()
        if w.shape[0] not in (4, self._b.shape[0]) or not np.isfinite(w).all():
            raise AllocationError(
                f"wanted: expected {self._b.shape[0]} or 4 finite values, got {w.tolist()}"
            )
        c = self._c
        s = ardupilot_one(np.ascontiguousarray(w[-4:]), c.s0, c.v, c.torque, self.thr_mix,
                          self._hover_t, self._half_t, self._yaw_min, self._yaw_max,
                          self._t_min, self._t_max)  # fmt: skip
        u = self._lo.copy()
        u[c.live] = self._lo_live + self._span_live * s
        return Allocation(u, self._b @ u)
