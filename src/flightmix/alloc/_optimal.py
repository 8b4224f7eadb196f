"""``optimal``: deliver the wanted wrench whenever it is attainable, else the best attainable one.

Method: *direct allocation* on the exact attainable set (Durham, "Constrained control
allocation", J. Guidance, Control, and Dynamics 16(4), 1993; "Facet-based direct allocation"
over zonotope facets as in Petersen and Bodson's survey "Constrained quadratic programming
techniques for control allocation", IEEE TCST 14(1), 2006, section II). Our own code.

The attainable set of the ``Fz, Qx, Qy, Qz`` rows is a zonotope around the centre ``c`` (all
actuators mid-range). Its facets are precomputed once (:func:`flightmix.model._effectiveness.
facet_normals`); each facet fixes every generator not parallel to it at a bound (the sign of
its normal component) and leaves the generators that span it free. A point ``z`` (relative to
the centre) has gauge ``t = max_j (a_j . z) / b_j``: it is attainable iff ``t <= 1``. Its
boundary image ``y = z / t`` lies on facet ``j``; there the fixed generators are at their bounds
and the free ones solve the same problem one dimension down (a facet of a symmetric multirotor
can hold more than ``d - 1`` generators: the recursion handles it exactly). Then ``u(z) = t
u(y)`` (relative to mid-range), inside the bounds since ``t <= 1``. This is exact, closed form,
continuous in ``z``, and costs a few small matrix products per call.

Priority when the wanted wrench is not attainable (``priority``):

- ``"thrust"`` (default): keep the thrust (clamped to what is attainable with zero torque),
  and scale the torque down, direction preserved, to the largest attainable fraction.
- ``"attitude"``: keep the torque direction with the largest attainable fraction of it at any
  thrust, then the thrust nearest the wanted one at that torque.

Side forces are not controlled (rows ``Fz, Qx, Qy, Qz`` only).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.alloc._base import Allocation, AllocationError, Allocator
from flightmix.model import facet_normals

Array = NDArray[np.float64]
#: A generator counts as parallel to a facet when its normal component is below this fraction
#: of its length.
PARALLEL_RTOL = 1e-9
#: Scaled torques and thrusts stay this fraction inside the boundary (rounding).
INSIDE = 1.0 - 1e-12


@dataclass(eq=False)
class _Node:
    """Direct allocation on the centred zonotope ``{G v : |v_i| <= 1}``, ``G`` (r, k) of rank
    r (its own coordinates)."""

    g: Array
    inv: Array | None = None
    a: Array = field(default_factory=lambda: np.zeros((0, 0)))
    b: Array = field(default_factory=lambda: np.zeros(0))
    signs: Array = field(default_factory=lambda: np.zeros((0, 0)))
    free: list[NDArray[np.intp]] = field(default_factory=list)
    basis: list[Array] = field(default_factory=list)
    child: list[_Node] = field(default_factory=list)

    @classmethod
    def build(cls, g: Array) -> _Node:
        r, k = g.shape
        if k == r:
            return cls(g, inv=np.asarray(np.linalg.inv(g), dtype=np.float64))
        n = facet_normals(g)
        a = np.vstack([n, -n])
        proj = a @ g
        length = np.linalg.norm(g, axis=0)
        par = np.abs(proj) <= PARALLEL_RTOL * length[None, :]
        signs = np.where(par, 0.0, np.sign(proj))
        b = np.abs(proj).sum(axis=1)
        node = cls(g, a=a, b=b, signs=signs)
        cache: dict[tuple[int, ...], tuple[NDArray[np.intp], Array, _Node]] = {}
        for j in range(a.shape[0]):
            free = np.flatnonzero(par[j])
            key = tuple(free.tolist())
            if key not in cache:
                sub = g[:, free]
                u, _, _ = np.linalg.svd(sub, full_matrices=False)
                basis = u[:, : r - 1]
                cache[key] = (free, basis, cls.build(basis.T @ sub))
            f, bs, ch = cache[key]
            node.free.append(f)
            node.basis.append(bs)
            node.child.append(ch)
        return node

    def solve_one(self, z: Array) -> Array:
        """``v`` (k,) with ``G v = z`` and ``|v| <= 1`` (z attainable); on the boundary along
        the ray through ``z`` when it is not."""
        if self.inv is not None:
            v: Array = np.clip(self.inv @ z, -1.0, 1.0)
            return v
        ratios = (self.a @ z) / self.b
        j = int(np.argmax(ratios))
        t = float(ratios[j])
        k = self.g.shape[1]
        if t <= 1e-300:
            return np.zeros(k)
        y = z / t
        v = self.signs[j].copy()
        free = self.free[j]
        if free.size:
            resid = y - self.g @ v
            v[free] = self.child[j].solve_one(self.basis[j].T @ resid)
        scaled: Array = v * min(t, 1.0) if t <= 1.0 else v
        return scaled

    def solve_many(self, z: Array) -> Array:
        """Batch of :meth:`solve_one`: ``z`` (N, r) -> ``v`` (N, k)."""
        n_rows, k = z.shape[0], self.g.shape[1]
        if self.inv is not None:
            out: Array = np.clip(z @ self.inv.T, -1.0, 1.0)
            return out
        ratios = (z @ self.a.T) / self.b
        j = np.argmax(ratios, axis=1)
        t = ratios[np.arange(n_rows), j]
        v = np.zeros((n_rows, k))
        pos = t > 1e-300
        for jj in np.unique(j[pos]):
            rows = np.flatnonzero(pos & (j == jj))
            y = z[rows] / t[rows, None]
            vv = np.broadcast_to(self.signs[jj], (rows.size, k)).copy()
            free = self.free[jj]
            if free.size:
                resid = y - vv @ self.g.T
                vv[:, free] = self.child[jj].solve_many(resid @ self.basis[jj])
            v[rows] = vv * np.minimum(t[rows], 1.0)[:, None]
        return v


class OptimalAllocator(Allocator):
    """Exact allocation on the attainable set (see the module docstring).

    Parameters
    ----------
    effectiveness, lower, upper
        As for every allocator.
    priority
        ``"thrust"`` or ``"attitude"``: what is kept when the wanted wrench is not attainable.
    """

    name = "optimal"

    def __init__(
        self,
        effectiveness: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        *,
        priority: str = "thrust",
    ) -> None:
        super().__init__(effectiveness, lower, upper)
        if priority not in ("thrust", "attitude"):
            raise AllocationError(f"optimal: priority is 'thrust' or 'attitude', got {priority!r}")
        self.priority = priority
        lo, hi = self.lower, self.upper
        self._live = hi - lo > 0
        self._mid = 0.5 * (lo + hi)
        self._half = 0.5 * (hi - lo)
        w = self._w
        self._centre = w @ self._mid
        scale = np.abs(w).max(axis=1)
        self._scale = np.where(scale > 0, 1.0 / np.where(scale > 0, scale, 1.0), 1.0)
        g = (w[:, self._live] * self._half[self._live]) * self._scale[:, None]
        u, s, _ = np.linalg.svd(g, full_matrices=False)
        r = int(np.sum(s > 1e-9 * max(float(s[0]) if s.size else 0.0, 1e-300)))
        if r == 0:
            raise AllocationError("optimal: no working actuator")
        self._q = u[:, :r]  # scaled ambient -> node coordinates
        self._root = _Node.build(self._q.T @ g)
        self._rank = r
        root = self._root
        if root.inv is None:
            self._a4 = root.a @ self._q.T  # half-spaces in scaled ambient coordinates
            self._b4 = root.b
        else:  # a parallelotope: its facets are the rows of inv
            a = np.vstack([root.inv, -root.inv]) @ self._q.T
            self._a4, self._b4 = a, np.ones(a.shape[0])
        # torque projection (attitude priority): facets of the Qx, Qy, Qz rows
        gt = g[1:4]
        nt = facet_normals(gt)
        if nt.shape[0]:
            at = np.vstack([nt, -nt])
            self._at: Array | None = at
            self._bt = np.abs(at @ gt).sum(axis=1)
        else:
            self._at = None
            self._bt = np.zeros(0)

    # -- geometry in scaled coordinates (relative to the centre) ----------------------------
    def _scaled(self, w4: Array) -> Array:
        out: Array = (w4 - self._centre) * self._scale
        return out

    def _targets(self, w4: Array) -> Array:
        """The wrench to deliver (N, 4) in scaled, centred coordinates."""
        z = self._scaled(w4)
        a, b = self._a4, self._b4
        inside = np.all(z @ a.T <= b * (1 + 1e-12) + 1e-15, axis=1)
        if np.all(inside):
            return z
        out = z.copy()
        bad = np.flatnonzero(~inside)
        zb = z[bad]
        thrust = zb.copy()
        thrust[:, 1:] = -self._centre[1:] * self._scale[1:]  # zero torque
        torque = zb[:, 1:] - thrust[:, 1:]
        if self.priority == "attitude" and self._at is not None:
            start = np.broadcast_to(thrust[0, 1:], torque.shape)
            lam = self._ray_fraction(self._at, self._bt, start, torque)
            tq = thrust[:, 1:] + lam[:, None] * torque
            thrust[:, 0] = self._clamp_axis0(zb[:, 0], tq)
            out[bad, 1:] = tq
            out[bad, 0] = thrust[:, 0]
            return out
        thrust[:, 0] = self._clamp_axis0(zb[:, 0], thrust[:, 1:])
        lam = self._ray_fraction(a, b, thrust, np.hstack([np.zeros((bad.size, 1)), torque]))
        out[bad, 0] = thrust[:, 0]
        out[bad, 1:] = thrust[:, 1:] + lam[:, None] * torque
        return out

    @staticmethod
    def _ray_fraction(a: Array, b: Array, start: Array, d: Array) -> Array:
        """Largest ``lam`` in ``[0, 1]`` (N,) with ``start + lam d`` inside ``a x <= b``."""
        slack = np.maximum(b[None, :] - start @ a.T, 0.0)
        rate = d @ a.T
        up = rate > 0
        lim = np.where(up, slack / np.where(up, rate, 1.0), np.inf)
        out: Array = np.clip(lim.min(axis=1) * INSIDE, 0.0, 1.0)
        return out

    def _clamp_axis0(self, t: Array, rest: Array) -> Array:
        """Clamp the thrust coordinate ``t`` (N,) into the attainable interval at the other
        coordinates ``rest`` (N, 3) (the interval's middle if it is empty)."""
        a, b = self._a4, self._b4
        slack = b[None, :] - rest @ a[:, 1:].T
        a0 = a[:, 0]
        pos, neg = a0 > 1e-15, a0 < -1e-15
        hi = np.where(pos, slack / np.where(pos, a0, 1.0), np.inf).min(axis=1)
        lo = np.where(neg, slack / np.where(neg, a0, 1.0), -np.inf).max(axis=1)
        hi_in = lo + (hi - lo) * INSIDE
        lo_in = hi - (hi - lo) * INSIDE
        mid = 0.5 * (lo + hi)
        return np.where(lo <= hi, np.clip(t, lo_in, hi_in), np.where(np.isfinite(mid), mid, t))

    # -- allocation ---------------------------------------------------------------------------
    def _commands(self, wanted4: Array) -> Array:
        z = self._targets(wanted4)
        v = self._root.solve_many(z @ self._q)
        u = np.broadcast_to(self._mid, (z.shape[0], self._mid.shape[0])).copy()
        u[:, self._live] += v * self._half[self._live]
        return u

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """One wanted wrench (``B``'s rows or ``Fz, Qx, Qy, Qz``): the scalar path of the
        direct allocation (same result as :meth:`allocate_batch`)."""
        w = np.asarray(wanted, dtype=np.float64).ravel()
        if w.shape[0] not in (4, self._b.shape[0]) or not np.all(np.isfinite(w)):
            raise AllocationError(
                f"wanted: expected {self._b.shape[0]} or 4 finite values, got {w.tolist()}"
            )
        z = self._targets(w[-4:].reshape(1, 4))[0]
        v = self._root.solve_one(self._q.T @ z)
        u = self._mid.copy()
        u[self._live] += v * self._half[self._live]
        u = np.clip(u, self._lo, self._hi)
        return Allocation(u, self._b @ u)

    def attainable(self, wanted4: ArrayLike) -> NDArray[np.bool_]:
        """Whether each wanted ``Fz, Qx, Qy, Qz`` row (N, 4) is attainable."""
        z = self._scaled(np.asarray(wanted4, dtype=np.float64).reshape(-1, 4))
        out: NDArray[np.bool_] = np.all(z @ self._a4.T <= self._b4 * (1 + 1e-9), axis=1)
        return out
