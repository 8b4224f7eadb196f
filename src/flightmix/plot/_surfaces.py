"""Servos on a schematic aircraft: what a surface does (:func:`classify_surface`) and where it
is drawn (:func:`place_surfaces`), for the fixed-wing and airframe layouts of
:mod:`flightmix.plot._geometry` (numpy only). Lengths in m, page coordinates.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flightmix.analysis import Vector
from flightmix.errors import one_line
from flightmix.plot._glyphs import LABEL_CHARS, Polygon, SurfaceGlyph


@dataclass(frozen=True)
class SurfaceSpec:
    """A servo output to place: its name, board output, torque (Qx, Qy, Qz) per unit command
    and how the mixer drives it."""

    name: str
    output: int
    effect: Vector
    detail: str


def classify_surface(effect: Sequence[float]) -> str:
    """The role of a servo from the torque (Qx, Qy, Qz) it makes per unit command.

    Axes with at least a quarter of the largest component count: roll alone is an ``aileron``,
    pitch an ``elevator``, yaw a ``rudder``, pitch and yaw a ``ruddervator``, roll and pitch an
    ``elevon``; anything else (no torque, or roll with yaw) is a plain ``servo``.

    >>> classify_surface((0, -0.5, 0.5)), classify_surface((1, 0, 0)), classify_surface((0, 0, 0))
    ('ruddervator', 'aileron', 'servo')
    """
    q = np.abs(np.asarray(effect, dtype=np.float64))
    top = float(q.max(initial=0.0))
    if top <= 0.0:
        return "servo"
    axes = frozenset(int(i) for i in np.flatnonzero(q >= 0.25 * top))
    return {
        frozenset({0}): "aileron",
        frozenset({1}): "elevator",
        frozenset({2}): "rudder",
        frozenset({1, 2}): "ruddervator",
        frozenset({0, 1}): "elevon",
    }.get(axes, "servo")


def _side_from_name(name: str) -> str | None:
    """``left``/``right`` when the name says so (``aileron_left``, ``elevon-r``, ``port``)."""
    low = name.lower()
    if any(w in low for w in ("left", "port")) or low.endswith(("_l", "-l")):
        return "left"
    if any(w in low for w in ("right", "starboard")) or low.endswith(("_r", "-r")):
        return "right"
    return None


def _side_of(name: str, role: str, effect: Vector, inverted_v: bool) -> str | None:
    """Left or right from the name, else from the signs of the torques (None if unknown).

    A surface behind the CG on the right wing makes roll and pitch of the same sign (an elevon,
    or an aileron with a pitch part); on an inverted V-tail the right panel makes pitch and yaw
    of the same sign, on an upright one of opposite signs.
    """
    named = _side_from_name(name)
    if named is not None:
        return named
    qx, qy, qz = effect
    if role in ("elevon", "aileron") and abs(qx * qy) > 1e-12:
        return "right" if qx * qy > 0 else "left"
    if role == "ruddervator" and abs(qy * qz) > 1e-12:
        same = qy * qz > 0
        return "right" if same == inverted_v else "left"
    return None


def place_surfaces(
    specs: Sequence[SurfaceSpec], *, span: float, inverted_v: bool = True
) -> tuple[tuple[SurfaceGlyph, ...], tuple[Polygon, ...], tuple[str, ...]]:
    """Put servos on a schematic aircraft by what they do; return surfaces, outline, notes.

    The aircraft (top view, nose up, wing through the CG) is sized by ``span``. Ailerons and
    elevons go on the wing's trailing edge, elevators on the tailplane, rudders on the fin,
    ruddervators on the two tail panels; a side comes from the name or the torque signs
    (see :func:`_side_of`), else the wing is filled right, left, right, ... . Other servos are
    drawn as small boxes beside the aircraft.
    """
    s = span
    glyphs: list[SurfaceGlyph] = []
    notes: list[str] = []
    roles = [classify_surface(sp.effect) for sp in specs]
    used_sides: dict[str, list[str]] = {}
    free_slot = 0
    parts = {"fuselage"}
    for sp, role in zip(specs, roles, strict=True):
        shown = one_line(sp.name, LABEL_CHARS)
        side = _side_of(sp.name, role, sp.effect, inverted_v)
        same_role = sum(1 for r in roles if r == role)
        if role in ("aileron", "elevon") and side is None:
            side = (
                "both" if same_role == 1 else ("right", "left")[len(used_sides.get(role, [])) % 2]
            )
            if same_role > 1:
                notes.append(f"out{sp.output} {shown}: side not known, drawn {side}")
        elif role == "ruddervator" and side is None:
            side = ("left", "right")[len(used_sides.get(role, [])) % 2]
            notes.append(f"out{sp.output} {shown}: side not known, drawn {side}")
        elif role in ("elevator", "rudder"):
            side = "centre"
        used_sides.setdefault(role, []).append(side or "")
        outlines: tuple[Polygon, ...]
        if role in ("aileron", "elevon"):
            parts.add("wing")
            outlines = _mirrored(_rect(0.22 * s, 0.48 * s, -0.085 * s, -0.035 * s), side or "both")
        elif role == "elevator":
            parts.add("tailplane")
            outlines = (_rect(-0.17 * s, 0.17 * s, -0.50 * s, -0.47 * s),)
        elif role == "rudder":
            parts.add("fin")
            outlines = (_rect(-0.012 * s, 0.012 * s, -0.53 * s, -0.485 * s),)
        elif role == "ruddervator":
            parts.add("vtail")
            panel = (
                (0.03 * s, -0.475 * s),
                (0.19 * s, -0.505 * s),
                (0.19 * s, -0.53 * s),
                (0.03 * s, -0.51 * s),
            )
            outlines = _mirrored(panel, side or "right")
        else:
            side = "centre"
            x0 = 0.62 * s
            y0 = 0.25 * s - 0.12 * s * free_slot
            free_slot += 1
            outlines = (_rect(x0, x0 + 0.06 * s, y0, y0 + 0.06 * s),)
            notes.append(f"out{sp.output} {shown}: no single clear torque, drawn beside")
        named = _side_from_name(sp.name) is not None
        place = "" if side in (None, "both", "centre") or named else f" {side}"
        label = f"{shown}{place} (out {sp.output})"
        glyphs.append(
            SurfaceGlyph(
                sp.name, sp.output, role, side or "centre", sp.effect, outlines, label, sp.detail
            )
        )
    body = _aircraft_outline(s, parts) if specs else ()
    return tuple(glyphs), body, tuple(notes)


def _rect(x0: float, x1: float, y0: float, y1: float) -> Polygon:
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _mirrored(poly: Polygon, side: str) -> tuple[Polygon, ...]:
    """``poly`` (drawn on the right) on the right, the left (mirrored) or both sides."""
    left = tuple((-x, y) for x, y in poly)
    if side == "right":
        return (poly,)
    if side == "left":
        return (left,)
    return (poly, left)


def _aircraft_outline(s: float, parts: set[str]) -> tuple[Polygon, ...]:
    """Fuselage, wing and tail of the schematic aircraft (span ``s``), as needed."""
    out: list[Polygon] = [_rect(-0.035 * s, 0.035 * s, -0.53 * s, 0.40 * s)]
    if "wing" in parts or len(parts) > 1:
        out.append(
            (
                (-0.5 * s, -0.085 * s),
                (0.5 * s, -0.085 * s),
                (0.5 * s, 0.03 * s),
                (0.035 * s, 0.07 * s),
                (-0.035 * s, 0.07 * s),
                (-0.5 * s, 0.03 * s),
            )
        )
    if "tailplane" in parts:
        out.append(_rect(-0.18 * s, 0.18 * s, -0.50 * s, -0.43 * s))
    if "fin" in parts:
        out.append(_rect(-0.012 * s, 0.012 * s, -0.53 * s, -0.40 * s))
    if "vtail" in parts:
        panel: Polygon = (
            (0.03 * s, -0.43 * s),
            (0.19 * s, -0.47 * s),
            (0.19 * s, -0.53 * s),
            (0.03 * s, -0.51 * s),
        )
        out.extend(_mirrored(panel, "both"))
    return tuple(out)
