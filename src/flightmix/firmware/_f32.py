"""Rounding Python floats to binary32, fast: one value or a whole list in one C call.

>>> round_f32(0.1)
0.10000000149011612
>>> round_f32_list([0.1, 1.0, float("inf")])
[0.10000000149011612, 1.0, inf]
"""

from __future__ import annotations

from array import array
from collections.abc import Iterable

__all__ = ["round_f32", "round_f32_list"]

_ONE = array("f", [0.0])


def round_f32(x: float) -> float:
    """``x`` rounded to the nearest binary32 (NaN and infinities kept; overflow gives inf)."""
    _ONE[0] = x
    return _ONE[0]


def round_f32_list(xs: Iterable[float]) -> list[float]:
    """Each value of ``xs`` rounded to the nearest binary32, as a list of Python floats."""
    return array("f", xs).tolist()
