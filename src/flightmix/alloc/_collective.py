"""Shared arithmetic of the "throttle plus attitude mix" strategies (ArduPilot, Betaflight).

Both peers write every motor as ``throttle + mix_i`` in a normalised range ``[0, 1]`` and move
the throttle, or scale the mix, to fit. Here that is done for any effectiveness: actuator
``i``'s normalised value is

    s_i = (u_i - lower_i) / (upper_i - lower_i) = s0_i + T v_i + x_i,

with ``T = -Fz`` the collective (upwards), ``v`` the normalised pseudo-inverse thrust column
and ``x = S q`` the normalised mix of the torques ``q``. For a symmetric multirotor ``v`` is
the same on every motor and this is exactly the peers' ``throttle + mix`` form; the throttle
interval that fits a mix ``x`` is ``[low(x), high(x)]`` (``_interval`` of
:mod:`flightmix.alloc._kernels`, where each strategy is one compiled kernel), the peers'
``[-min mix, 1 - max mix]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.alloc._base import AllocationError, pinv_mixer

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Collective:
    """Normalised pseudo-inverse mix of a multirotor (see the module docstring).

    Attributes
    ----------
    live
        Actuators with a range (n,).
    s0, v
        Offset and thrust direction (n_live,): ``s = s0 + T v + x``.
    torque
        (n_live, 3): normalised mix per unit Qx, Qy, Qz.
    """

    live: NDArray[np.bool_]
    s0: Array
    v: Array
    torque: Array

    @classmethod
    def of(cls, w4: Array, lower: Array, upper: Array) -> Collective:
        """From the ``Fz, Qx, Qy, Qz`` rows and the bounds."""
        r = upper - lower
        live = r > 0
        p = pinv_mixer(w4, lower, upper)[live] / r[live, None]
        v = -p[:, 0]
        if not live.any() or np.any(v <= 0):
            raise AllocationError(
                "this strategy needs every working actuator to lift with the collective "
                "(a multirotor's motors)"
            )
        return cls(live, -lower[live] / r[live], v, p[:, 1:4])

    def half_throttle(self) -> float:
        """The collective that puts the motors nearest mid-range (0.5): exact when ``v`` and
        ``s0`` are uniform, least squares otherwise."""
        return float(np.dot(0.5 - self.s0, self.v) / np.dot(self.v, self.v))

    def actuators(self, s: Array, lower: Array, upper: Array) -> Array:
        """Actuator values (N, n) of the live actuators' normalised values ``s`` (N, n_live)
        (stopped actuators at their lower bound)."""
        u = np.broadcast_to(lower, (s.shape[0], lower.shape[0])).copy()
        u[:, self.live] = lower[self.live] + (upper - lower)[self.live] * s
        return u
