"""Hover after motor failures: whether the working motors hold the hover, and with what margin.

:func:`hover_verdict` takes the thrust and torque rows of the motors left, their bounds and
their attainable set (:mod:`flightmix.analysis._attainable`), and says whether the hover
wrench ``(Fz, 0, 0, 0)`` is attainable, whether it is controllable (ACAI > 0) and in which
directions there is no authority at all (:class:`Hover`), for
:func:`flightmix.analysis.analyse`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis._attainable import Halfspaces, acai, distance_to_zonotope, ray_limit

__all__ = ["ROWS", "Hover", "hover_verdict"]

Array = NDArray[np.float64]
#: Labels of the four controlled rows.
ROWS: tuple[str, ...] = ("Fz", "Qx", "Qy", "Qz")


@dataclass(frozen=True, eq=False)
class Hover:
    """Hover (or any wanted wrench at zero torque) after the failures.

    Attributes
    ----------
    feasible
        The wrench ``(Fz, 0, 0, 0)`` is attainable.
    controllable
        ACAI > 0: some margin in every direction of (Fz, Qx, Qy, Qz).
    acai
        Du-Quan-Cai index (mixed units, as the paper: N and N m, or normalised).
    lost
        Axes (``Fz``, ``+Qz``, ...) with no authority at all in that direction at hover.
    """

    feasible: bool
    controllable: bool
    acai: float
    lost: tuple[str, ...]

    def verdict(self) -> str:
        """One plain sentence."""
        if not self.feasible:
            return (
                "cannot hover: the working motors cannot make this thrust with zero torque; "
                "the vehicle will come down"
            )
        if self.controllable:
            return f"can hover under full control (ACAI {self.acai:.4g} > 0)"
        lost = ", ".join(self.lost) if self.lost else "a torque direction"
        return (
            "can hold the thrust but NOT control attitude at hover: the hover point is on the "
            f"edge of the attainable set (ACAI 0; no authority towards {lost}). A rank check "
            "would say fine; the vehicle is not controllable (consider --give-up Qz)"
        )


def hover_verdict(
    w_live: Array, lo_live: Array, hi_live: Array, h4: Halfspaces, limits: Array, fz: float
) -> Hover:
    """The hover verdict at collective ``fz`` of the live motors (thrust and torque rows
    ``w_live``, (4, n), bounds ``lo_live``, ``hi_live``; ``h4`` their attainable set, ``limits``
    the torque slice's axis limits, (3, 2)): whether the hover is attainable, its ACAI, and
    the directions (``+thrust``, ``-Qz``, ...) it has no margin in."""
    hover_w = np.array([fz, 0.0, 0.0, 0.0])
    size = float(np.abs(w_live).sum(axis=1).max() * np.abs(hi_live - lo_live).max())
    feasible = distance_to_zonotope(w_live, lo_live, hi_live, hover_w) <= 1e-9 * size
    index = acai(w_live, lo_live, hi_live, hover_w)
    lost = []
    for k, name in enumerate(ROWS):
        for j, sign in enumerate("-+"):
            if k == 0:
                e = np.zeros(4)
                e[0] = -1.0 if sign == "+" else 1.0  # +thrust is -Fz
                lim = ray_limit(h4, hover_w, e) if h4.a.shape[0] else 0.0
            else:
                lim = float(limits[k - 1, j])
            if feasible and lim <= 1e-9 * size:
                lost.append(f"{sign}{'thrust' if k == 0 else name}")
    return Hover(bool(feasible), bool(feasible and index > 0), float(index), tuple(lost))
