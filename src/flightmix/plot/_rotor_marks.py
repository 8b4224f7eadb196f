"""Where the marks of a rotor go in a top view (numpy only, page coordinates in m): the spin
arrow on its disc (:func:`spin_arc`), its label beside it (:func:`label_groups`), and where an
edge-on rotor's spin is seen from (:func:`seen_from`), for :mod:`flightmix.plot._draw`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import Spin
from flightmix.plot._glyphs import RotorGlyph

__all__ = ["label_groups", "seen_from", "spin_arc"]

_ARC_SWEEP_DEG = 270.0
_ARC_START_DEG = 120.0
_ARC_POINTS = 40


def seen_from(axis: Sequence[float]) -> str:
    """Where a spin stated "seen from the thrust side" is seen from, for an edge-on rotor."""
    x, y = axis[0], axis[1]
    if abs(x) >= abs(y):
        return "seen from ahead" if x > 0 else "seen from behind"
    return "seen from the right" if y > 0 else "seen from the left"


def spin_arc(r: RotorGlyph, spin: Spin) -> NDArray[np.float64]:
    """Points of a spin arrow on ``r``'s disc (page coordinates), in the direction of travel:
    a 270 degree arc, counter-clockwise for ``CCW``."""
    sign = 1.0 if spin == "CCW" else -1.0
    start = math.radians(_ARC_START_DEG)
    t = start + sign * np.linspace(0.0, math.radians(_ARC_SWEEP_DEG), _ARC_POINTS)
    axp = np.asarray(r.axis_page, dtype=np.float64)
    horizontal = float(np.hypot(*axp))
    rot = math.atan2(axp[1], axp[0]) if horizontal > 1e-6 else 0.0
    a = 0.3 * r.diameter_m * max(abs(r.axis[2]), 0.06)  # semi-axis along the tilt
    b = 0.3 * r.diameter_m
    x = a * np.cos(t)
    y = b * np.sin(t)
    c, s = math.cos(rot), math.sin(rot)
    pts = np.column_stack([r.centre[0] + c * x - s * y, r.centre[1] + s * x + c * y])
    return pts


def label_groups(
    rotors: Sequence[RotorGlyph], *, nose_prop: bool = False
) -> list[tuple[tuple[float, float], str, str, float]]:
    """Where each rotor's label goes: (anchor, ha, va, vertical offset in points).

    A label sits just outside its disc, away from the centre of the vehicle; the labels of a
    coaxial pair share one anchor beyond the pair and are stacked, upper first. With
    ``nose_prop`` (a fixed wing) a rotor on the centreline ahead of the centre is labelled on
    its right, clear of the nose marker.
    """
    out: list[tuple[tuple[float, float], str, str, float]] = []
    for r in rotors:
        hub = r.true_centre
        mates = [o for o in rotors if math.dist(o.true_centre, hub) < 1e-6]
        dist = math.hypot(*hub)
        ux, uy = (hub[0] / dist, hub[1] / dist) if dist > 1e-9 else (0.0, -1.0)
        d = r.diameter_m
        n = len(mates)
        k = mates.index(r)
        edge_on = abs(r.axis[2]) < 0.3
        if n == 1 and abs(hub[0]) < 1e-9 and (edge_on or (nose_prop and hub[1] > 0)):
            # a propeller on the centreline seen edge-on (tractor, pusher), or ahead of the
            # centre on a fixed wing: labelled on its right, clear of the fuselage and the nose
            out.append(((r.centre[0] + 0.62 * d, r.centre[1]), "left", "center", 0.0))
            continue
        if n == 1:
            anchor = (r.centre[0] + ux * 0.62 * d, r.centre[1] + uy * 0.62 * d)
        elif abs(ux) > 0.35:  # a pair left or right of the centre: just beyond its outer disc
            edge = max(math.copysign(1.0, ux) * o.centre[0] + o.diameter_m / 2 for o in mates)
            anchor = (math.copysign(edge + 0.12 * d, ux), hub[1])
        else:  # a pair above or below the centre
            edge = max(math.copysign(1.0, uy) * o.centre[1] + o.diameter_m / 2 for o in mates)
            anchor = (hub[0], math.copysign(edge + 0.12 * d, uy))
        ha = "left" if ux > 0.35 else "right" if ux < -0.35 else "center"
        line = 11.0
        if n > 1 and abs(ux) > 0.35:  # a pair's labels beside it, centred on the hub
            va, dy = "center", ((n - 1) / 2 - k) * line
        elif uy < -0.35:
            va, dy = "top", -k * line
        elif uy > 0.35:
            va, dy = "bottom", (n - 1 - k) * line
        else:
            va, dy = "center", ((n - 1) / 2 - k) * line
        out.append((anchor, ha, va, dy))
    return out
