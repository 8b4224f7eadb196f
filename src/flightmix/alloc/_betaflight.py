"""``betaflight``: Betaflight's mixer, throttle shift and airmode.

Written from Betaflight's description of its mixer (betaflight/betaflight
``src/main/flight/mixer.c``, and the Betaflight wiki "Airmode"). Our own code, in the
normalised form of :mod:`flightmix.alloc._collective` (``s = s0 + T v + mix``; Betaflight's
``throttle + motorMix`` for a symmetric frame):

- The roll, pitch and yaw mix is computed. If it spans more than the motor range (no collective
  fits it: ``motorMixRange > 1``), it is scaled down until it just fits, and with airmode the
  throttle is set to mid-range (0.5).
- Otherwise, with airmode (or when the throttle is above mid-range), the throttle is shifted
  into the interval that fits the mix (``constrain(throttle, -mixMin, 1 - mixMax)``).
- Motors are clipped to the range. Without airmode, at low throttle a motor that would go
  below the bottom is clipped (attitude is lost there, as in Betaflight).

The wanted wrench is delivered exactly whenever its pseudo-inverse mix is inside the bounds.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.alloc._base import Allocation, AllocationError, Allocator
from flightmix.alloc._collective import Collective
from flightmix.alloc._kernels import betaflight_batch, betaflight_one

Array = NDArray[np.float64]


class BetaflightAllocator(Allocator):
    """Betaflight throttle shift / airmode (see the module docstring).

    Parameters
    ----------
    effectiveness, lower, upper
        As for every allocator.
    airmode
        Betaflight's AIRMODE (default on).
    """

    name = "betaflight"

    def __init__(
        self, effectiveness: ArrayLike, lower: ArrayLike, upper: ArrayLike, *, airmode: bool = True
    ) -> None:
        super().__init__(effectiveness, lower, upper)
        self._c = Collective.of(self._w, self.lower, self.upper)
        self.airmode = bool(airmode)
        self._half_t = self._c.half_throttle()
        live = self._c.live
        self._lo_live = self._lo[live]
        self._span_live = (self._hi - self._lo)[live]

    def _commands(self, wanted4: Array) -> Array:
        """Every row through the compiled loop (:func:`flightmix.alloc._kernels.
        betaflight_batch`: :func:`~flightmix.alloc._kernels.betaflight_one` per row)."""
        c = self._c
        s = betaflight_batch(wanted4, c.s0, c.v, c.torque, self.airmode, self._half_t)
        return c.actuators(s, self._lo, self._hi)

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """One command through the compiled loop (:func:`flightmix.alloc._kernels.
        betaflight_one`), the kernel of the batch."""
        w = np.asarray(wanted, dtype=np.float64).ravel()
        if w.shape[0] not in (4, self._b.shape[0]) or not np.isfinite(w).all():
            raise AllocationError(
                f"wanted: expected {self._b.shape[0]} or 4 finite values, got {w.tolist()}"
            )
        c = self._c
        s = betaflight_one(np.ascontiguousarray(w[-4:]), c.s0, c.v, c.torque, self.airmode,
                           self._half_t)  # fmt: skip
        u = self._lo.copy()
        u[c.live] = self._lo_live + self._span_live * s
        return Allocation(u, self._b @ u)
