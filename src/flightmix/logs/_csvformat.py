"""CSV text for batch outputs, byte for byte what Python's ``"%.9g" % x`` and ``"%d"`` print.

The outputs CSV has always printed each raw value (float32) with ``%.9g`` (nine significant
digits: the float32 reads back exactly) and each pulse width with ``%d``. Doing that with
Python's ``%`` operator costs about 5 s per million rows; :func:`format_rows` does it in a
compiled loop (numba, both cores) with exact integer arithmetic, so the text is identical.

How a value is printed (``%.9g``, as CPython does it): round the exact binary value to nine
significant digits (ties to even), giving the decimal exponent ``X``; if ``-4 <= X < 9``
print it in fixed notation with ``8 - X`` decimals, else in exponential notation; then strip
trailing zeros and a trailing point. The loop handles zero (``0``, ``-0``), ``nan``, ``inf``,
``-inf`` and every normal float32 whose ``X`` is in -4..8, which covers every raw output the
mixer produces (they lie in [0, 1]). Anything else (exponential notation, subnormals) is
flagged and printed by Python's own ``%`` operator, so the result is always exact.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.jit import HAVE_JIT, njit, prange

#: Bytes reserved per printed value: the longest ``%.9g`` in fixed notation is
#: ``-0.000123456789`` (15 bytes); an int32 is at most 11.
CELL_BYTES = 16

_POW10 = np.array([10**i for i in range(19)], dtype=np.int64)
#: 10**-3 .. 10**9 as float64 (index X + 3 holds 10**X).
_POW10F = np.array([10.0**x for x in range(-3, 10)], dtype=np.float64)


def _put_uint(buf: Any, pos: int, value: int) -> int:
    """Write the decimal digits of ``value`` (>= 0) at ``buf[pos]``; return the new position."""
    digits = 1
    t = value
    while t >= 10:
        t //= 10
        digits += 1
    end = pos + digits
    t = value
    for i in range(digits):
        buf[end - 1 - i] = 48 + t % 10
        t //= 10
    return end


def _put_g9(buf: Any, pos: int, bits: int, value: float, pow10: Any, pow10f: Any) -> int:
    """Write ``"%.9g"`` of the float32 ``value`` (bit pattern ``bits``); -1 if Python must do it."""
    sign = bits >> 31
    e = (bits >> 23) & 0xFF
    f = bits & 0x7FFFFF
    if e == 255:
        if f != 0:  # CPython prints every NaN as 'nan', whatever its sign bit
            buf[pos] = 110
            buf[pos + 1] = 97
            buf[pos + 2] = 110
            return pos + 3
        if sign:
            buf[pos] = 45
            pos += 1
        buf[pos] = 105
        buf[pos + 1] = 110
        buf[pos + 2] = 102
        return pos + 3
    if e == 0:
        if f != 0:
            return -1  # subnormal: exponential notation
        if sign:
            buf[pos] = 45
            pos += 1
        buf[pos] = 48
        return pos + 1
    m = np.int64(f | 0x800000)  # value = m * 2**p exactly
    p = np.int64(e) - 150
    if p >= 7 or p < -63:  # value >= 2**30 or tiny: not fixed notation with 64-bit integers
        return -1
    # The decimal exponent X of value (corrected below if rounding carries).
    v = np.float64(value)
    x10 = -3
    while x10 < 8 and v >= pow10f[x10 + 4]:
        x10 += 1
    if v < 1e-3:
        return -1
    d = 0
    q = np.int64(0)
    for _ in range(3):
        if x10 < -3 or x10 > 8:
            return -1
        d = 8 - x10  # decimals in fixed notation, 0..11
        if p >= 0:
            q = (m << p) * pow10[d]
        else:
            big = m * pow10[d]  # < 2**24 * 10**11 < 2**63
            q = big >> -p
            rem = big - (q << -p)
            half = np.int64(1) << (-p - 1)
            if rem > half or (rem == half and (q & 1) == 1):
                q += 1
        if q >= 1000000000:
            x10 += 1
        elif q < 100000000:  # pragma: no cover - x10 is never too large
            x10 -= 1
        else:
            break
    if q >= 1000000000 or q < 100000000:  # pragma: no cover
        return -1
    if sign:
        buf[pos] = 45
        pos += 1
    scale = pow10[d]
    whole = q // scale
    frac = q - whole * scale
    pos = _put_uint(buf, pos, whole)
    while d > 0 and frac % 10 == 0:
        frac //= 10
        d -= 1
    if d > 0:
        buf[pos] = 46
        pos += 1
        end = pos + d
        for i in range(d):
            buf[end - 1 - i] = 48 + frac % 10
            frac //= 10
        pos = end
    return pos


def _put_int(buf: Any, pos: int, value: int) -> int:
    if value < 0:
        buf[pos] = 45
        return _put_uint(buf, pos + 1, -value)
    return _put_uint(buf, pos, value)


def _format_row(
    n: int, raw: Any, raw_bits: Any, pwm: Any, buf: Any, pos: int, pow10: Any, pow10f: Any
) -> int:
    """Format row ``n`` at ``buf[pos]``; return the end, or -1 if Python must print it."""
    start = pos
    n_raw = raw_bits.shape[1]
    for i in range(n_raw):
        pos = _put_g9(buf, pos, raw_bits[n, i], raw[n, i], pow10, pow10f)
        if pos < 0:
            return -1
        buf[pos] = 44
        pos += 1
    n_pwm = pwm.shape[1]
    for i in range(n_pwm):
        pos = _put_int(buf, pos, pwm[n, i])
        buf[pos] = 44 if i + 1 < n_pwm else 10
        pos += 1
    return pos if pos > start else start


def _format_block(
    b: int,
    rows: int,
    raw: Any,
    raw_bits: Any,
    pwm: Any,
    buf: Any,
    row_bytes: int,
    ends: Any,
    pow10: Any,
    pow10f: Any,
) -> None:
    """Rows ``b * rows`` on, written one after the other from ``buf[b * rows * row_bytes]``;
    ``ends[n]`` is where row n ends (a row Python must print is skipped: ``ends[n] < 0``)."""
    pos = b * rows * row_bytes
    for n in range(b * rows, min(raw_bits.shape[0], (b + 1) * rows)):
        end = _format_row(n, raw, raw_bits, pwm, buf, pos, pow10, pow10f)
        if end < 0:
            ends[n] = -pos - 1
        else:
            ends[n] = end
            pos = end


def _format_all(
    raw: Any,
    raw_bits: Any,
    pwm: Any,
    buf: Any,
    row_bytes: int,
    ends: Any,
    rows: int,
    pow10: Any,
    pow10f: Any,
) -> None:
    for b in range((raw_bits.shape[0] + rows - 1) // rows):
        _format_block(b, rows, raw, raw_bits, pwm, buf, row_bytes, ends, pow10, pow10f)


def _format_all_threads(
    raw: Any,
    raw_bits: Any,
    pwm: Any,
    buf: Any,
    row_bytes: int,
    ends: Any,
    rows: int,
    pow10: Any,
    pow10f: Any,
) -> None:
    for b in _prange((raw_bits.shape[0] + rows - 1) // rows):
        _format_block(b, rows, raw, raw_bits, pwm, buf, row_bytes, ends, pow10, pow10f)


if njit is not None:
    _prange: Any = prange
    _jit = njit(cache=True, nogil=True, inline="always")
    _put_uint = _jit(_put_uint)
    _put_g9 = _jit(_put_g9)
    _put_int = _jit(_put_int)
    _format_row = _jit(_format_row)
    _format_block = _jit(_format_block)
    format_kernel: Callable[..., None] = njit(cache=True, nogil=True, parallel=True)(
        _format_all_threads
    )
else:  # pragma: no cover
    _prange = range
    format_kernel = _format_all

#: Rows per task of :func:`format_kernel` (a task writes its rows one after the other).
BLOCK_ROWS = 4096


def python_row(raw: NDArray[np.float32], pwm: NDArray[np.int32]) -> bytes:
    """One row as Python's ``%`` operator prints it (the reference, and the fallback)."""
    fmt = ",".join(["%.9g"] * raw.shape[0] + ["%d"] * pwm.shape[0]) + "\n"
    return (fmt % (*raw.tolist(), *pwm.tolist())).encode("ascii")


class RowFormatter:
    """Formats batches of rows into CSV bytes, reusing its buffer from call to call."""

    def __init__(self) -> None:
        self._buf = np.empty(0, dtype=np.uint8)
        self._ends = np.empty(0, dtype=np.int64)

    def format(self, raw: NDArray[np.float32], pwm: NDArray[np.int32]) -> list[memoryview]:
        """The CSV lines of ``raw`` (N, R) float32 and ``pwm`` (N, P) int32, one per row, as
        pieces to write one after the other (views of a buffer reused by the next call)."""
        n = raw.shape[0]
        if n == 0:
            return []
        if not HAVE_JIT:  # pragma: no cover - the pure-Python loop would be slower than this
            return [memoryview(b"".join(python_row(raw[i], pwm[i]) for i in range(n)))]
        row_bytes = CELL_BYTES * (raw.shape[1] + pwm.shape[1])
        if self._buf.shape[0] < n * row_bytes:
            self._buf = np.empty(n * row_bytes, dtype=np.uint8)
            self._ends = np.empty(n, dtype=np.int64)
        buf, ends = self._buf, self._ends[:n]
        raw32 = np.ascontiguousarray(raw, dtype=np.float32)
        pwm32 = np.ascontiguousarray(pwm, dtype=np.int32)
        format_kernel(
            raw32, raw32.view(np.uint32), pwm32, buf, row_bytes, ends, BLOCK_ROWS, _POW10, _POW10F
        )
        view = memoryview(buf)  # type: ignore[arg-type]
        pieces: list[memoryview] = []
        bad = np.flatnonzero(ends < 0)
        cuts = sorted({*range(0, n, BLOCK_ROWS), *bad.tolist(), *(bad + 1).tolist()} - {n})
        for j, first in enumerate(cuts):
            last = cuts[j + 1] if j + 1 < len(cuts) else n  # rows first..last-1
            if ends[first] < 0:  # one row Python prints (exponential notation)
                pieces.append(memoryview(python_row(raw[first], pwm[first])))
                continue
            begin = _start_of(first, ends, row_bytes)
            pieces.append(view[begin : int(ends[last - 1])])
        return pieces


def _start_of(n: int, ends: NDArray[np.int64], row_bytes: int) -> int:
    """Where row ``n`` (not a skipped one) starts in the buffer."""
    if n % BLOCK_ROWS == 0:
        return n * row_bytes
    prev = int(ends[n - 1])
    return prev if prev >= 0 else -prev - 1
