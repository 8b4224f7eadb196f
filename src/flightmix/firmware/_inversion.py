"""The firmware's own float32 inversion of a canned mixer table, operation for operation.

At every boot the ROSflight firmware (``src/mixer.cpp``, ``Mixer::invert_mixer``) turns a canned
effectiveness table ``A`` (10 x 10, rows wrench components, columns outputs) into the matrix it
applies: it runs Eigen's ``JacobiSVD<Matrix<float, 10, 10>>`` with full U and V, sets the rank
threshold to ``10 * FLT_EPSILON``, computes ``pinv = svd.solve(Identity)``, and stores
``u[j][i] = pinv(i, j)``, with every entry of magnitude under ``1e-6f`` set to zero.

This module performs the same float32 operations in the same order as Eigen 5.0.1 (the version
the firmware pins) compiled for x86-64 with SSE and without fused multiply-adds, so the result is
the firmware's in every bit. What that build does, read from Eigen's sources:

* The matrix is square and of fixed size, so the QR preconditioner (FullPivHouseholderQR) is
  never run (``qr_preconditioner_should_do_anything`` is false for a square fixed-size matrix):
  the work matrix is ``A / max|A|`` and U and V start as identities.
* Sweeps over the pairs ``(p, q)``, ``p = 1..9``, ``q = 0..p-1``, until no off-diagonal pair exceeds
  ``max(FLT_MIN, 2 * FLT_EPSILON * maxDiagEntry)``. Each pair is made diagonal by
  ``real_2x2_jacobi_svd`` (one rotation to symmetrise the 2 x 2 block, then
  ``JacobiRotation::makeJacobi``) and the two rotations are applied to the rows and columns of the
  work matrix and to the columns of U and V. Rotations are element-wise (no sums), each product and
  sum rounded to float32.
* Singular values are the absolute diagonal (U's column negated for a negative entry), times the
  scale, then selection-sorted in decreasing order (the first largest is taken, then swapped).
* ``solve``: rank ``r`` = the singular values not below ``sigma_0 * 10 * FLT_EPSILON``;
  ``tmp = U[:, :r]^T`` (a product with the identity, exact), each row ``k`` times ``1 / sigma_k``
  (Eigen's diagonal inverse: a reciprocal, then a product), then ``V[:, :r] @ tmp`` through Eigen's
  general matrix product (GEMM, since 10 is at least ``EIGEN_CACHEFRIENDLY_PRODUCT_THRESHOLD``).
  Without FMA its register block is 8 rows (two SSE packets) by 4 columns; rows 0..7, and any row
  in the last two columns, sum the depth ``k = 0..r-1`` in order; rows 8 and 9 in columns 0..7 go
  through the kernel's "swapped" one-row path, which keeps four partial sums (``k mod 4``) over the
  first ``4 * (r // 4)`` terms, adds them as ``(c0 + c1) + (c2 + c3)`` and then the rest in order.

A board whose arithmetic differs (the STM32H7 build contracts products and sums into fused
multiply-adds) can hold different last bits; this is the x86-64 (software-in-the-loop) result.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import MixerError

__all__ = ["eigen_jacobi_svd", "eigen_pinv", "invert_mixer"]

_F32 = np.float32
_ZERO = _F32(0.0)
_ONE = _F32(1.0)
_TWO = _F32(2.0)
_EPS = _F32(np.finfo(np.float32).eps)
_TINY = _F32(np.finfo(np.float32).tiny)  # FLT_MIN, Eigen's "considerAsZero"
#: The firmware's ``svd.setThreshold(10 * std::numeric_limits<float>::epsilon())``.
FIRMWARE_SVD_THRESHOLD = _F32(10) * _EPS
#: The firmware's ``kMixerZeroThreshold`` (``1.0e-6f``).
FIRMWARE_ZERO_BELOW = _F32(1.0e-6)

F32Array = NDArray[np.float32]


def _rotate(x: F32Array, y: F32Array, c: np.float32, s: np.float32) -> None:
    """Eigen's ``apply_rotation_in_the_plane``: ``x, y = c x + s y, c y - s x`` in place."""
    if c == _ONE and s == _ZERO:
        return  # Eigen returns early for the identity rotation (keeps the sign of zeros)
    xi = x.copy()
    yi = y.copy()
    x[:] = c * xi + s * yi
    y[:] = c * yi - s * xi


def _make_jacobi(x: np.float32, y: np.float32, z: np.float32) -> tuple[np.float32, np.float32]:
    """``JacobiRotation::makeJacobi(x, y, z)`` for reals: (c, s) diagonalising [[x, y], [y, z]]."""
    deno = _TWO * abs(y)
    if deno < _TINY:
        return _ONE, _ZERO
    tau = (x - z) / deno
    w = np.sqrt(tau * tau + _ONE)
    t = _ONE / (tau + w) if tau > _ZERO else _ONE / (tau - w)
    sign_t = _ONE if t > _ZERO else -_ONE
    n = _ONE / np.sqrt(t * t + _ONE)
    s = -sign_t * (y / abs(y)) * abs(t) * n
    return n, s


def _real_2x2_jacobi_svd(
    w: F32Array, p: int, q: int
) -> tuple[tuple[np.float32, np.float32], tuple[np.float32, np.float32]]:
    """Eigen's ``real_2x2_jacobi_svd(w, p, q)``: the left and right rotations, each (c, s)."""
    m00, m01, m10, m11 = w[p, p], w[p, q], w[q, p], w[q, q]
    t = m00 + m11
    d = m10 - m01
    if abs(d) < _TINY:
        c1, s1 = _ONE, _ZERO
    else:
        u = t / d
        tmp = np.sqrt(_ONE + u * u)
        s1 = _ONE / tmp
        c1 = u / tmp
    # m.applyOnTheLeft(0, 1, rot1): rows of the 2 x 2 block
    if not (c1 == _ONE and s1 == _ZERO):
        m00, m10 = c1 * m00 + s1 * m10, c1 * m10 - s1 * m00
        m01, m11 = c1 * m01 + s1 * m11, c1 * m11 - s1 * m01
    cr, sr = _make_jacobi(m00, m01, m11)
    # j_left = rot1 * j_right.transpose(), with j_right.transpose() = (cr, -sr)
    ot_c, ot_s = cr, -sr
    cl = c1 * ot_c - s1 * ot_s
    sl = c1 * ot_s + s1 * ot_c
    return (cl, sl), (cr, sr)


def _sweep(w: F32Array, u: F32Array, v: F32Array, max_diag: np.float32) -> None:
    """Eigen's Jacobi sweeps on the work matrix ``w``, accumulating into ``u`` and ``v``."""
    n = w.shape[0]
    precision = _TWO * _EPS  # Eigen stops at 2 * epsilon
    finished = False
    while not finished:
        finished = True
        for p in range(1, n):
            for q in range(p):
                threshold = max(_TINY, precision * max_diag)
                if abs(w[p, q]) > threshold or abs(w[q, p]) > threshold:
                    finished = False
                    (cl, sl), (cr, sr) = _real_2x2_jacobi_svd(w, p, q)
                    _rotate(w[p, :], w[q, :], cl, sl)  # work.applyOnTheLeft(p, q, j_left)
                    _rotate(u[:, p], u[:, q], cl, sl)  # U.applyOnTheRight(p, q, j_left^T)
                    _rotate(w[:, p], w[:, q], cr, -sr)  # work.applyOnTheRight(p, q, j_right)
                    _rotate(v[:, p], v[:, q], cr, -sr)  # V.applyOnTheRight(p, q, j_right)
                    max_diag = max(max_diag, abs(w[p, p]), abs(w[q, q]))


def eigen_jacobi_svd(matrix: NDArray[np.floating]) -> tuple[F32Array, F32Array, F32Array]:
    """Eigen's ``JacobiSVD`` of a square float32 matrix with full U and V, as Eigen computes it.

    Parameters
    ----------
    matrix
        Square matrix, shape (n, n); converted to float32 (dimensionless).

    Returns
    -------
    tuple of numpy.ndarray
        ``(u, s, v)``, float32: ``matrix ~= u @ diag(s) @ v.T``, singular values ``s`` sorted in
        decreasing order as Eigen sorts them.
    """
    a = np.array(matrix, dtype=np.float32)
    n = a.shape[0]
    if a.shape != (n, n):
        raise MixerError(f"expected a square matrix, got shape {a.shape}")
    scale = np.abs(a).max() if a.size else _ONE
    if not np.isfinite(scale):
        raise MixerError("the matrix has a non-finite entry")
    if scale == _ZERO:
        scale = _ONE
    w = a / scale
    u = np.eye(n, dtype=np.float32)
    v = np.eye(n, dtype=np.float32)
    max_diag = np.abs(np.diagonal(w)).max() if n else _ZERO

    with np.errstate(over="ignore"):  # tau * tau may overflow to inf, as in C (then t = 0)
        _sweep(w, u, v, max_diag)
    s = np.empty(n, dtype=np.float32)
    for i in range(n):
        d = w[i, i]
        s[i] = abs(d)
        if d < _ZERO:
            u[:, i] = -u[:, i]
    s = s * scale

    for i in range(n):
        pos = int(np.argmax(s[i:]))  # the first largest, as Eigen's maxCoeff(&pos)
        if s[i + pos] == _ZERO:
            break
        if pos:
            j = i + pos
            s[[i, j]] = s[[j, i]]
            u[:, [i, j]] = u[:, [j, i]]
            v[:, [i, j]] = v[:, [j, i]]
    return u, s, v


def _rank(s: F32Array, threshold: np.float32) -> int:
    """``SVDBase::rank()``: singular values from the end below ``max(s0 * threshold, FLT_MIN)``."""
    if s.size == 0:
        return 0
    nonzero = int(np.count_nonzero(s))  # s is sorted: the zeros are at the end
    limit = max(s[0] * threshold, _TINY)
    i = nonzero - 1
    while i >= 0 and s[i] < limit:
        i -= 1
    return i + 1


def _gemm(lhs: F32Array, rhs: F32Array) -> F32Array:
    """``lhs @ rhs`` summed in the order of Eigen's GEBP kernel (SSE, no FMA) for 10 x r x 10."""
    rows, depth = lhs.shape
    cols = rhs.shape[1]
    prod = lhs[:, :, None] * rhs[None, :, :]  # (rows, depth, cols), each product rounded
    out = np.zeros((rows, cols), dtype=np.float32)
    for k in range(depth):
        out = out + prod[:, k, :]
    # Rows past the two-packet blocks (8 rows), in the 4-column blocks: four partial sums.
    first_single_row = (rows // 8) * 8
    cols4 = (cols // 4) * 4
    if first_single_row < rows and cols4 > 0:
        part = prod[first_single_row:, :, :cols4]
        end4 = (depth // 4) * 4
        c = [np.zeros((rows - first_single_row, cols4), dtype=np.float32) for _ in range(4)]
        for k in range(end4):
            c[k % 4] = c[k % 4] + part[:, k, :]
        total = (c[0] + c[1]) + (c[2] + c[3])
        for k in range(end4, depth):
            total = total + part[:, k, :]
        out[first_single_row:, :cols4] = total
    return out


def eigen_pinv(
    matrix: NDArray[np.floating], threshold: float = float(FIRMWARE_SVD_THRESHOLD)
) -> F32Array:
    """``JacobiSVD(matrix).setThreshold(threshold).solve(Identity)`` as Eigen computes it.

    Parameters
    ----------
    matrix
        Matrix, shape (10, 10), float32 (dimensionless). The summation order of the final product
        is that of Eigen's kernel for 10 rows (a block of 8, then 2 single rows).
    threshold
        Singular values below ``threshold * sigma_max`` count as zero (the firmware's
        ``10 * FLT_EPSILON``).

    Returns
    -------
    numpy.ndarray
        The pseudo-inverse, shape (n, n), float32.
    """
    if np.shape(matrix) != (10, 10):
        raise MixerError(f"expected a 10 x 10 matrix, got shape {np.shape(matrix)}")
    u, s, v = eigen_jacobi_svd(matrix)
    r = _rank(s, _F32(threshold))
    n = s.size
    if r == 0:
        return np.zeros((n, n), dtype=np.float32)
    inv = (_ONE / s[:r]).astype(np.float32)
    tmp = inv[:, None] * u[:, :r].T  # diag(1/s) * (U^T I): a reciprocal, then a product
    return _gemm(v[:, :r], tmp)


def invert_mixer(table: NDArray[np.floating]) -> F32Array:
    """The matrix the firmware applies for a canned table: ``Mixer::invert_mixer``, bit for bit.

    Parameters
    ----------
    table
        Canned effectiveness table, shape (10, 10), float32: rows wrench components
        (Fx, Fy, Fz, Qx, Qy, Qz, u6..u9), columns outputs.

    Returns
    -------
    numpy.ndarray
        Applied mixing matrix, shape (10, 10), float32, input x output: ``pinv(table)^T``, with
        every entry of magnitude under ``1e-6`` set to zero.

    Examples
    --------
    >>> from flightmix.firmware._canned import stored_table
    >>> m = invert_mixer(stored_table(1))  # quad_plus
    >>> float(m[2, 0]), float(m[5, 1])
    (-1.0, -0.2500000596046448)
    """
    pinv = eigen_pinv(np.asarray(table, dtype=np.float32))
    applied = pinv.T.copy()
    applied[np.abs(applied) < FIRMWARE_ZERO_BELOW] = _ZERO
    return applied
