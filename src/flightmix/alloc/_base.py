"""The one small interface every allocation strategy implements.

An :class:`Allocator` is made from an effectiveness matrix ``B`` (6 x n, rows Fx, Fy, Fz, Qx,
Qy, Qz; or 4 x n, rows Fz, Qx, Qy, Qz) and actuator bounds ``lower``, ``upper`` (n,), in the
units of ``B``'s columns (raw throttle for a normalised mixer, rotor speed squared for a
physical one). It turns a wanted wrench (6 or 4 long, in ``B``'s row order and units) into
actuator commands inside the bounds, and reports the wrench they deliver (``B @ commands``):

>>> import numpy as np
>>> from flightmix.alloc._strategies import strategy
>>> b = np.array([[-0.25] * 4, [-0.7071, -0.7071, 0.7071, 0.7071],
...               [0.7071, -0.7071, -0.7071, 0.7071], [1.0, -1.0, 1.0, -1.0]])
>>> a = strategy("optimal", b, 0.0, 1.0)
>>> out = a.allocate([-0.5, 0.1, 0.0, 0.0])
>>> np.allclose(out.delivered, [-0.5, 0.1, 0.0, 0.0])
True

The multirotor strategies control the rows ``Fz, Qx, Qy, Qz``
(:data:`flightmix.model._effectiveness.THRUST_TORQUE_ROWS`); wanted side forces are ignored (a flat
multirotor has none), and the delivered wrench reports what the commands make on every row of
``B``. Columns whose bounds are equal (a stopped rotor) are held at that value.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import AllocationError
from flightmix.model import thrust_torque_rows

__all__ = ["Allocation", "AllocationError", "Allocator", "pinv_mixer"]

Array = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Allocation:
    """What an allocator commands and what the vehicle then gets.

    Attributes
    ----------
    commands : (n,) or (N, n)
        Actuator values, inside ``[lower, upper]``.
    delivered : (m,) or (N, m)
        ``B @ commands``: the wrench in ``B``'s rows (6 or 4).
    """

    commands: Array
    delivered: Array


class Allocator(ABC):
    """Base class: effectiveness and bounds in, ``allocate`` / ``allocate_batch`` out.

    Subclasses implement :meth:`_commands` (a batch of wanted ``Fz, Qx, Qy, Qz`` rows to
    actuator values) and may override :meth:`allocate` with a faster single-command path.
    """

    #: The strategy's name (``firmware``, ``px4``, ...).
    name: ClassVar[str] = "base"

    def __init__(self, effectiveness: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> None:
        b = np.array(effectiveness, dtype=np.float64)
        if b.ndim != 2 or b.shape[0] not in (4, 6) or b.shape[1] == 0:
            raise AllocationError(
                f"effectiveness: expected a 6 x n or 4 x n matrix, got shape {b.shape}"
            )
        if not np.all(np.isfinite(b)):
            raise AllocationError("effectiveness: every entry must be finite")
        n = b.shape[1]
        lo = np.broadcast_to(np.asarray(lower, dtype=np.float64), (n,)).copy()
        hi = np.broadcast_to(np.asarray(upper, dtype=np.float64), (n,)).copy()
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))) or np.any(hi < lo):
            raise AllocationError("bounds: expected finite lower <= upper for every actuator")
        b.setflags(write=False)
        lo.setflags(write=False)
        hi.setflags(write=False)
        self._b = b
        self._lo = lo
        self._hi = hi
        self._w = thrust_torque_rows(b)
        self._w.setflags(write=False)

    # -- the interface ------------------------------------------------------------------------
    @property
    def effectiveness(self) -> Array:
        """The effectiveness matrix (6 x n or 4 x n), read-only."""
        return self._b

    @property
    def lower(self) -> Array:
        """Lower actuator bounds (n,)."""
        return self._lo

    @property
    def upper(self) -> Array:
        """Upper actuator bounds (n,)."""
        return self._hi

    @property
    def n_actuators(self) -> int:
        """Number of actuators (columns)."""
        return int(self._b.shape[1])

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """Commands (n,) and delivered wrench for one wanted wrench (``B``'s rows, or the 4
        rows ``Fz, Qx, Qy, Qz``)."""
        w = np.asarray(wanted, dtype=np.float64).reshape(1, -1)
        out = self.allocate_batch(w)
        return Allocation(out.commands[0], out.delivered[0])

    def allocate_batch(self, wanted: ArrayLike) -> Allocation:
        """Commands (N, n) and delivered wrenches (N, m) for N wanted wrenches (N, m) or
        (N, 4) (``Fz, Qx, Qy, Qz``)."""
        w = np.asarray(wanted, dtype=np.float64)
        if w.ndim != 2 or w.shape[1] not in (4, self._b.shape[0]):
            raise AllocationError(
                f"wanted: expected shape (N, {self._b.shape[0]}) or (N, 4), got {w.shape}"
            )
        if not np.all(np.isfinite(w)):
            raise AllocationError("wanted: every entry must be finite")
        w4 = w[:, 2:6] if w.shape[1] == 6 else w
        u = np.clip(self._commands(np.ascontiguousarray(w4)), self._lo, self._hi)
        return Allocation(u, u @ self._b.T)

    @abstractmethod
    def _commands(self, wanted4: Array) -> Array:
        """Actuator values (N, n) for wanted ``Fz, Qx, Qy, Qz`` rows (N, 4)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(n={self.n_actuators})"


def pinv_mixer(w4: Array, lower: Array, upper: Array) -> Array:
    """The pseudo-inverse (n, 4) of the ``Fz, Qx, Qy, Qz`` rows, weighted by each actuator's
    range (as :func:`flightmix.design.design_mixer` does), zero for stopped actuators.

    ``diag(r) pinv(W diag(r))`` with ``r = upper - lower``: with equal ranges this is
    ``pinv(W)``.
    """
    r = np.asarray(upper, dtype=np.float64) - np.asarray(lower, dtype=np.float64)
    live = r > 0
    p = np.zeros((w4.shape[1], w4.shape[0]))
    if live.any():
        scaled = w4[:, live] * r[live]
        p[live] = r[live, None] * np.linalg.pinv(scaled)
    return p
