"""The effectiveness matrix of a vehicle on its own: its controlled rows, rank and facet planes.

``G`` (d, n) is an effectiveness matrix: the wrench per unit of each actuator's value (mixer
input order ``Fx, Fy, Fz, Qx, Qy, Qz``; a multirotor controls the rows ``Fz, Qx, Qy, Qz``,
:func:`thrust_torque_rows`). Pure functions on numpy arrays, with no actuator ranges: both the
allocators (:mod:`flightmix.alloc`) and the attainable-set geometry that adds the ranges
(:mod:`flightmix.analysis._attainable`) stand on them.
"""

from __future__ import annotations

from itertools import combinations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.errors import AllocationError

#: Rows of a 6 x n effectiveness matrix that a multirotor controls: Fz, Qx, Qy, Qz.
THRUST_TORQUE_ROWS: tuple[int, ...] = (2, 3, 4, 5)
#: Relative tolerance for rank decisions and for merging facet normals.
RANK_RTOL = 1e-9

Array = NDArray[np.float64]


def thrust_torque_rows(effectiveness: ArrayLike) -> Array:
    """The 4 x n rows ``Fz, Qx, Qy, Qz`` of a 6 x n effectiveness (a 4 x n one is returned as
    it is).

    >>> thrust_torque_rows(np.arange(12.0).reshape(6, 2)).tolist()
    [[4.0, 5.0], [6.0, 7.0], [8.0, 9.0], [10.0, 11.0]]
    """
    b = np.asarray(effectiveness, dtype=np.float64)
    if b.ndim != 2 or b.shape[0] not in (4, 6):
        raise AllocationError(
            f"expected a 6 x n or 4 x n effectiveness matrix, got shape {b.shape}"
        )
    return b[list(THRUST_TORQUE_ROWS)].copy() if b.shape[0] == 6 else b.copy()


def _row_scale(g: Array) -> Array:
    """Per-row scale making the rows comparable (N against N m against per-Omega^2 gains)."""
    s = np.abs(g).max(axis=1)
    return np.where(s > 0, 1.0 / np.where(s > 0, s, 1.0), 1.0)


def rank(g: ArrayLike) -> int:
    """Numerical rank of ``g`` with its rows scaled to a common size (:data:`RANK_RTOL`)."""
    a = np.asarray(g, dtype=np.float64)
    if a.size == 0:
        return 0
    a = a * _row_scale(a)[:, None]
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.sum(s > RANK_RTOL * max(float(s[0]), 1e-300))) if s.size else 0


def facet_normals(g: ArrayLike) -> Array:
    """Unit normals of the facet planes of the zonotope of ``g`` (d, n): one per distinct
    hyperplane spanned by d - 1 independent generators, up to sign (F, d).

    Requires ``rank(g) == d``; returns an empty (0, d) array otherwise.
    """
    a = np.asarray(g, dtype=np.float64)
    d, n = a.shape
    if rank(a) < d:
        return np.zeros((0, d))
    if d == 1:
        return np.ones((1, 1))
    scale = _row_scale(a)
    cols = np.linalg.norm(a * scale[:, None], axis=0)
    scaled = a * scale[:, None] / np.where(cols > 0, cols, 1.0)
    normals: list[Array] = []
    keys: set[tuple[float, ...]] = set()
    for sub in combinations(range(n), d - 1):
        m = scaled[:, list(sub)]
        u, s, _ = np.linalg.svd(m, full_matrices=True)
        if s.size < d - 1 or s[-1] <= 1e-7 * max(float(s[0]), 1e-300):
            continue
        v = u[:, -1] * scale  # back to the original coordinates
        v /= np.linalg.norm(v)
        k = int(np.argmax(np.abs(v) > 1e-12))
        if v[k] < 0:
            v = -v
        key = tuple(np.round(v, 8).tolist())
        if key in keys:
            continue
        keys.add(key)
        normals.append(v)
    return np.array(normals).reshape(-1, d)
