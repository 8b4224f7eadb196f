"""The attainable wrench set of a vehicle: exact polytope geometry of its actuator ranges.

Everything here is a pure function on numpy arrays. ``G`` (d, n) is an effectiveness matrix (a
wrench per unit of each actuator's value) and ``lower``, ``upper`` (n,) the actuator ranges. The
*attainable set* is

    Z = { G u : lower <= u <= upper },

a zonotope: the Minkowski sum of the n segments ``[lower_i, upper_i] g_i`` (Durham, "Constrained
control allocation", J. Guidance 16(4), 1993: the "attainable moment subset"). It is a convex
polytope, computed here exactly (no sampling):

- :func:`zonotope_halfspaces`: its facets. In d dimensions every facet is parallel to d - 1
  linearly independent generators; its normal ``n`` is orthogonal to them and its offset is the
  support function ``n . c + sum_i h_i |n . g_i|`` (centre ``c = G (lower + upper) / 2``,
  half-ranges ``h``). Degenerate generators (several in one facet, as in every symmetric
  multirotor) give the same normal many times; duplicates are merged.
- :func:`zonotope_volume`: the closed form ``sum over d-subsets S of |det G_S| prod_S (upper -
  lower)`` (McMullen; Shephard, "Combinatorial properties of associated zonotopes", 1974).
- :func:`slice_halfspaces`, :func:`polytope_vertices`, :func:`polytope_volume`: the section at a
  fixed coordinate (the torques attainable at one collective thrust), its vertices (scipy's
  half-space intersection from a Chebyshev centre) and volume (convex hull).
- :func:`ray_limit`: how far one can go from a point in a direction (axis limits).
- :func:`acai`: the *available control authority index* of Du, Quan, Yang and Cai
  ("Controllability analysis for multirotor helicopter rotor degradation and failure",
  J. Guidance, Control, and Dynamics 38(5), 2015, arXiv:1403.5986): the signed Euclidean
  distance from a wanted wrench to the boundary of the attainable set, positive inside (the
  smallest facet distance), negative outside (minus the distance to the set), and 0 when the
  set is flat (rank below d: every point of it is on its boundary).

Multirotor coordinates: the 4-D set uses the rows ``Fz, Qx, Qy, Qz`` of the 6 x n
effectiveness (mixer input order; ``Fz`` is negative upwards, NED), see
:func:`flightmix.model.thrust_torque_rows`.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import AllocationError
from flightmix.model import facet_normals

#: ACAI at or below this fraction of the set's size counts as zero (not controllable).
ACAI_RTOL = 1e-9

Array = NDArray[np.float64]


def _bounds(g: Array, lower: ArrayLike, upper: ArrayLike) -> tuple[Array, Array]:
    lo = np.broadcast_to(np.asarray(lower, dtype=np.float64), (g.shape[1],)).copy()
    hi = np.broadcast_to(np.asarray(upper, dtype=np.float64), (g.shape[1],)).copy()
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise AllocationError("actuator bounds must be finite")
    if np.any(hi < lo):
        raise AllocationError("every actuator needs lower <= upper")
    return lo, hi


@dataclass(frozen=True, eq=False)
class Halfspaces:
    """A polytope ``{x : A x <= b}`` with unit-length rows of ``A`` (F, d) and ``b`` (F,)."""

    a: Array
    b: Array

    def contains(self, x: ArrayLike, tol: float = 0.0) -> NDArray[np.bool_]:
        """Whether each point of ``x`` ((d,) or (N, d)) satisfies every inequality within
        ``tol``."""
        p = np.asarray(x, dtype=np.float64)
        out: NDArray[np.bool_] = np.all(p @ self.a.T <= self.b + tol, axis=-1)
        return out

    def margin(self, x: ArrayLike) -> NDArray[np.float64]:
        """The smallest ``b - A x`` (distance to the nearest facet plane; negative outside)."""
        p = np.asarray(x, dtype=np.float64)
        out: NDArray[np.float64] = np.min(self.b - p @ self.a.T, axis=-1)
        return out


def zonotope_halfspaces(g: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> Halfspaces:
    """The facets of the attainable set ``{g u : lower <= u <= upper}`` as half-spaces.

    Parameters
    ----------
    g : array_like (d, n)
        Effectiveness (wrench per unit actuator value).
    lower, upper : array_like (n,) or scalar
        Actuator ranges.

    Returns
    -------
    Halfspaces
        ``A`` (2F, d) unit normals (each plane twice, both signs) and ``b`` (2F,) the support.
        Empty when the set is flat (rank below d).

    Examples
    --------
    The unit square from two unit generators on [0, 1]:

    >>> h = zonotope_halfspaces(np.eye(2), 0.0, 1.0)
    >>> sorted(zip((h.a.round(6) + 0.0).tolist(), h.b.round(6).tolist()))
    [([-1.0, 0.0], 0.0), ([0.0, -1.0], 0.0), ([0.0, 1.0], 1.0), ([1.0, 0.0], 1.0)]
    """
    a = np.asarray(g, dtype=np.float64)
    lo, hi = _bounds(a, lower, upper)
    n = facet_normals(a)
    if n.shape[0] == 0:
        return Halfspaces(np.zeros((0, a.shape[0])), np.zeros(0))
    normals = np.vstack([n, -n])
    centre = a @ (0.5 * (lo + hi))
    half = 0.5 * (hi - lo)
    b = normals @ centre + np.abs(normals @ a) @ half
    return Halfspaces(normals, b)


def zonotope_volume(g: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> float:
    """Exact d-dimensional volume of ``{g u : lower <= u <= upper}`` (closed form).

    ``sum over d-subsets S of the generators of |det g_S| prod_{i in S} (upper_i - lower_i)``.

    >>> zonotope_volume([[1.0, 0.0, 1.0], [0.0, 1.0, 1.0]], 0.0, 1.0)  # a hexagon
    3.0
    """
    a = np.asarray(g, dtype=np.float64)
    lo, hi = _bounds(a, lower, upper)
    d, n = a.shape
    total = 0.0
    for sub in combinations(range(n), d):
        idx = list(sub)
        total += abs(float(np.linalg.det(a[:, idx]))) * float(np.prod(hi[idx] - lo[idx]))
    return total


def slice_halfspaces(h: Halfspaces, axis: int, value: float) -> Halfspaces:
    """The section ``x[axis] = value`` of ``h``, in the remaining coordinates (rows renormalised;
    rows that no longer involve them become 0 <= b or are dropped when always true).

    Raises ``ValueError`` when a dropped row is violated (the section is empty); callers should
    test :meth:`Halfspaces.contains` on a point first.
    """
    keep = [k for k in range(h.a.shape[1]) if k != axis]
    a = h.a[:, keep]
    b = h.b - h.a[:, axis] * value
    norm = np.linalg.norm(a, axis=1)
    live = norm > 1e-12
    if np.any(b[~live] < -1e-12 * max(1.0, float(np.abs(h.b).max(initial=0.0)))):
        raise AllocationError("the section is empty")
    return Halfspaces(a[live] / norm[live, None], b[live] / norm[live])


def chebyshev_centre(h: Halfspaces) -> tuple[Array, float]:
    """The centre and radius of the largest ball inside ``h`` (a linear program); radius <= 0
    when the polytope is empty or flat."""
    from scipy.optimize import linprog

    f, d = h.a.shape
    if f == 0:
        return np.zeros(d), 0.0
    c = np.zeros(d + 1)
    c[-1] = -1.0
    a_ub = np.hstack([h.a, np.ones((f, 1))])
    scale = max(1.0, float(np.abs(h.b).max()))
    res = linprog(
        c, A_ub=a_ub, b_ub=h.b / scale, bounds=[(None, None)] * d + [(None, None)],
        method="highs",
    )  # fmt: skip
    if res.status != 0:
        return np.zeros(d), 0.0
    x = np.asarray(res.x, dtype=np.float64) * scale
    return x[:d], float(x[d])


def polytope_vertices(h: Halfspaces) -> Array:
    """The vertices (V, d) of the bounded polytope ``h`` (exact, scipy half-space intersection);
    an empty (0, d) array when it has no interior."""
    from scipy.spatial import HalfspaceIntersection

    d = h.a.shape[1]
    centre, radius = chebyshev_centre(h)
    size = max(float(np.abs(h.b).max(initial=0.0)), 1e-300)
    if radius <= 1e-9 * size:
        return np.zeros((0, d))
    hs = np.hstack([h.a, -h.b[:, None]])
    pts = np.asarray(HalfspaceIntersection(hs, centre).intersections, dtype=np.float64)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    key = np.round(pts / (size * 1e-9)).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    return pts[np.sort(first)]


def polytope_volume(vertices: ArrayLike) -> float:
    """Volume of the convex hull of ``vertices`` (V, d); 0 for a flat or empty set."""
    from scipy.spatial import ConvexHull, QhullError

    v = np.asarray(vertices, dtype=np.float64)
    if v.shape[0] <= v.shape[1]:
        return 0.0
    try:
        return float(ConvexHull(v).volume)
    except QhullError:
        return 0.0


def ray_limit(h: Halfspaces, start: ArrayLike, direction: ArrayLike) -> float:
    """Largest ``s >= 0`` with ``start + s direction`` in ``h`` (``inf`` if unbounded, 0 when
    ``start`` is outside).

    >>> ray_limit(zonotope_halfspaces(np.eye(2), -1.0, 1.0), [0.5, 0.0], [1.0, 1.0])
    0.5
    """
    p = np.asarray(start, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    slack = h.b - h.a @ p
    scale = max(float(np.abs(h.b).max(initial=0.0)), 1e-300)
    if np.any(slack < -1e-9 * scale):
        return 0.0
    rate = h.a @ d
    up = rate > 1e-15 * max(float(np.linalg.norm(d)), 1e-300)
    if not np.any(up):
        return float("inf")
    return float(max(0.0, np.min(np.maximum(slack[up], 0.0) / rate[up])))


def distance_to_zonotope(
    g: ArrayLike, lower: ArrayLike, upper: ArrayLike, point: ArrayLike
) -> float:
    """Euclidean distance from ``point`` to ``{g u : lower <= u <= upper}`` (0 inside):
    a bounded least-squares problem (scipy ``lsq_linear``, BVLS)."""
    from scipy.optimize import lsq_linear

    a = np.asarray(g, dtype=np.float64)
    lo, hi = _bounds(a, lower, upper)
    p = np.asarray(point, dtype=np.float64)
    fixed = hi - lo <= 0
    target = p - a[:, fixed] @ lo[fixed]
    free = ~fixed
    if not free.any():
        return float(np.linalg.norm(target))
    res = lsq_linear(a[:, free], target, bounds=(lo[free], hi[free]), method="bvls", tol=1e-12)
    return float(np.linalg.norm(a[:, free] @ res.x - target))


def acai(g: ArrayLike, lower: ArrayLike, upper: ArrayLike, wrench: ArrayLike) -> float:
    """Du-Quan-Cai available control authority index of ``wrench`` (d,) for the attainable set
    of ``g`` (d, n) over ``[lower, upper]``.

    ``rho(w) = min { |w - x| : x on the boundary of Z }`` when ``w`` is in ``Z``, and
    ``-min { |w - x| : x in Z }`` when it is not. Inside a full-dimensional polytope the
    nearest boundary point lies on a facet plane, so ``rho`` is the smallest facet margin. When
    ``rank(g) < d`` the set is flat and a point of it is on its boundary: ``rho = 0``. Values
    within :data:`ACAI_RTOL` of the set's size are returned as exactly 0.

    Units: those of the wrench (mixed N and N m are compared as numbers, as in the paper).

    Examples
    --------
    A square of half-side 1 around the origin, and a point 0.25 from one side:

    >>> round(acai(np.eye(2), -1.0, 1.0, [0.75, 0.0]), 12)
    0.25
    >>> round(acai(np.eye(2), -1.0, 1.0, [2.0, 0.0]), 12)
    -1.0
    """
    a = np.asarray(g, dtype=np.float64)
    lo, hi = _bounds(a, lower, upper)
    w = np.asarray(wrench, dtype=np.float64)
    size = float(np.abs(a).sum(axis=1).max(initial=0.0) * np.abs(hi - lo).max(initial=0.0))
    tol = ACAI_RTOL * max(size, 1e-300)
    dist = distance_to_zonotope(a, lo, hi, w)
    if dist > tol:
        return -dist
    h = zonotope_halfspaces(a, lo, hi)
    if h.a.shape[0] == 0:
        return 0.0
    rho = float(h.margin(w))
    return rho if rho > tol else 0.0


@dataclass(frozen=True, eq=False)
class TorqueSlice:
    """The torques attainable at one collective command (section of the 4-D set).

    Attributes
    ----------
    fz
        The Fz command of the section (mixer units; negative upwards).
    halfspaces
        The section as half-spaces in (Qx, Qy, Qz).
    vertices
        Its vertices (V, 3); empty when the thrust is not attainable (or only on the boundary).
    volume
        Its volume (torque units cubed).
    axis_limits
        (3, 2): how far pure roll, pitch, yaw torque can go each way (-axis, +axis) from zero
        torque; zeros when zero torque is not attainable at this thrust.
    """

    fz: float
    halfspaces: Halfspaces
    vertices: Array
    volume: float
    axis_limits: Array


def torque_slice(h4: Halfspaces, fz: float) -> TorqueSlice:
    """The section of the 4-D (Fz, Qx, Qy, Qz) attainable set ``h4`` at ``Fz = fz``."""
    limits = np.zeros((3, 2))
    try:
        sec = slice_halfspaces(h4, 0, fz)
    except ValueError:
        return TorqueSlice(fz, Halfspaces(np.zeros((0, 3)), np.zeros(0)), np.zeros((0, 3)),
                           0.0, limits)  # fmt: skip
    verts = polytope_vertices(sec)
    vol = polytope_volume(verts)
    for k in range(3):
        for j, sign in enumerate((-1.0, 1.0)):
            e = np.zeros(3)
            e[k] = sign
            lim = ray_limit(sec, np.zeros(3), e) if verts.shape[0] else 0.0
            limits[k, j] = lim if np.isfinite(lim) else 0.0
    return TorqueSlice(fz, sec, verts, vol, limits)


def linear_region(mixer: ArrayLike, lower: ArrayLike, upper: ArrayLike, fz: float) -> Halfspaces:
    """The torques a linear mixer maps inside the actuator ranges at ``Fz = fz``.

    ``mixer`` (n, 4) maps (Fz, Qx, Qy, Qz) to actuator values; the region is
    ``{q : lower <= mixer @ (fz, q) <= upper}``. When ``mixer`` is a right inverse of the
    effectiveness, this is exactly the set of torques such a mixer delivers exactly (with no
    saturation scaling or clamping involved).
    """
    m = np.asarray(mixer, dtype=np.float64)
    lo = np.asarray(lower, dtype=np.float64)
    hi = np.asarray(upper, dtype=np.float64)
    base = m[:, 0] * fz
    a = np.vstack([m[:, 1:], -m[:, 1:]])
    b = np.concatenate([hi - base, base - lo])
    norm = np.linalg.norm(a, axis=1)
    live = norm > 1e-15
    if np.any(b[~live] < 0):
        return Halfspaces(np.array([[1.0, 0.0, 0.0]]), np.array([-1.0]))  # empty
    return Halfspaces(a[live] / norm[live, None], b[live] / norm[live])


def sample_polytope(h: Halfspaces, vertices: ArrayLike, count: int, seed: int = 0) -> Array:
    """``count`` points drawn uniformly from the polytope ``h`` (rejection from the bounding box
    of ``vertices``), reproducible for a given ``seed``."""
    v = np.asarray(vertices, dtype=np.float64)
    if v.shape[0] == 0 or count <= 0:
        return np.zeros((0, h.a.shape[1]))
    rng = np.random.default_rng(seed)
    lo, hi = v.min(axis=0), v.max(axis=0)
    out: list[Array] = []
    have = 0
    while have < count:
        pts = lo + (hi - lo) * rng.random((max(2 * (count - have), 64), v.shape[1]))
        pts = pts[h.contains(pts)]
        out.append(pts)
        have += pts.shape[0]
    return np.vstack(out)[:count]
