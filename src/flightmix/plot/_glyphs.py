"""The pieces of a top view (:class:`Layout`, :class:`RotorGlyph`, :class:`SurfaceGlyph`) and
its page coordinates (:func:`to_page`), as :mod:`flightmix.plot._geometry` builds them and
:mod:`flightmix.plot._draw` renders them (numpy only; see :mod:`flightmix.plot._geometry` for
the conventions). Lengths in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from flightmix.analysis import Spin, Vector

#: Characters of a surface's name shown beside it (names may be up to 100 long): longer ones
#: are cut in the middle, and control characters escaped, by :func:`flightmix.errors.one_line`.
LABEL_CHARS = 24

#: Arm length (m) of the nominal geometry drawn for canned mixers and inferred layouts.
NOMINAL_ARM_M = 0.25
#: Largest propeller diameter (m) of the nominal geometry (10 inch); smaller when crowded.
NOMINAL_PROP_M = 0.254
#: Wing span (m) of the nominal fixed-wing schematic.
NOMINAL_SPAN_M = 1.2

Point = tuple[float, float]
Polygon = tuple[Point, ...]
LayoutKind = Literal["multirotor", "fixedwing", "esc_calibration"]
Coaxial = Literal["upper", "lower", "pair"]


def to_page(x: float, y: float) -> Point:
    """Page coordinates ``(X, Y)`` (right, up) of body position ``(x, y)`` (forward, right).

    >>> to_page(1.0, 0.0), to_page(0.0, 1.0)
    ((0.0, 1.0), (1.0, 0.0))
    """
    return (float(y), float(x))


@dataclass(frozen=True)
class RotorGlyph:
    """One rotor as drawn.

    Attributes
    ----------
    number
        Motor number, 1-based: ``output + 1`` (the user guide's numbering).
    output
        Mixer output channel 0..9.
    position_m
        Where the rotor really is, body NED (m; for nominal and inferred layouts, nominal m).
    centre
        Where its disc is drawn, page coordinates: ``to_page(x, y)``, moved aside for a
        coaxial pair.
    axis
        Unit thrust axis, body NED (``(0, 0, -1)`` is up).
    spin
        ``"CCW"`` or ``"CW"`` as stated (seen from above, i.e. from the side the thrust points
        to); ``None`` when the mixer does not say (ESC calibration, a fixed-wing throttle).
    diameter_m
        Propeller diameter, drawn to scale.
    coaxial
        ``"upper"``/``"lower"`` for a coaxial pair whose order is known, ``"pair"`` when it is
        not (an inferred layout), else ``None``.
    label
        ``"rotor0 (out 0)"`` or ``"front_right (out 2)"`` (with ``upper``/``lower`` or a role
        such as ``throttle``).
    """

    number: int
    output: int
    position_m: Vector
    centre: Point
    axis: Vector
    spin: Spin | None
    diameter_m: float
    coaxial: Coaxial | None = None
    label: str = ""

    @property
    def true_centre(self) -> Point:
        """Page position of the rotor hub (for a coaxial pair, not where the disc is drawn)."""
        return to_page(self.position_m[0], self.position_m[1])

    @property
    def apparent_spin(self) -> Spin | None:
        """The spin as it looks in the top view.

        The stated spin is seen from the side the thrust points to; for a rotor whose thrust
        points down (axis z > 0) the top view sees it reversed. Edge-on rotors keep the stated
        spin.
        """
        if self.spin is None:
            return None
        if self.axis[2] > 1e-9:
            return "CW" if self.spin == "CCW" else "CCW"
        return self.spin

    @property
    def tilt_deg(self) -> float:
        """Angle (deg) between the thrust axis and straight up."""
        ax, ay, az = self.axis
        return math.degrees(math.atan2(math.hypot(ax, ay), -az))

    @property
    def axis_page(self) -> Point:
        """Horizontal part of the thrust axis in page coordinates (length = sin of the tilt)."""
        return to_page(self.axis[0], self.axis[1])

    @property
    def tilt_tip(self) -> Point | None:
        """Where the tilt arrow (the thrust axis seen from above) ends; ``None`` if upright.

        The arrow starts at the disc centre and is ``D (0.35 + 0.5 sin(tilt))`` long.
        """
        ax, ay = self.axis_page
        horizontal = math.hypot(ax, ay)
        if self.tilt_deg <= 1.0 or horizontal <= 1e-6:
            return None
        length = self.diameter_m * (0.35 + 0.5 * horizontal)
        return (
            self.centre[0] + ax / horizontal * length,
            self.centre[1] + ay / horizontal * length,
        )


@dataclass(frozen=True)
class SurfaceGlyph:
    """A servo output (a control surface) as drawn, placed schematically by what it does.

    Attributes
    ----------
    name
        What it is called (``aileron``, or the airframe's name for it).
    output
        Mixer output channel 0..9.
    role
        ``aileron``, ``elevator``, ``rudder``, ``ruddervator``, ``elevon``, or ``servo`` for one
        that makes no single clear torque (drawn beside the vehicle).
    side
        ``left``, ``right``, ``both`` or ``centre``.
    effect
        Torque (Qx, Qy, Qz) per unit servo command: normalised for mixers, N m for airframes.
    outlines
        The polygons drawn for it (page coordinates); two for an aileron on both wings.
    label
        ``"aileron (out 0)"``.
    detail
        How the mixer drives it (``out1 = -0.5 Qy + 0.5 Qz``) or its torque per unit.
    """

    name: str
    output: int
    role: str
    side: str
    effect: Vector
    outlines: tuple[Polygon, ...]
    label: str
    detail: str = ""


@dataclass(frozen=True)
class Layout:
    """Everything the top view shows, in page coordinates (m).

    Attributes
    ----------
    title, subtitle
        What is drawn and how far to trust the geometry (nominal, inferred, to scale).
    kind
        ``multirotor``, ``fixedwing`` or ``esc_calibration``.
    rotors, surfaces
        The actuators.
    body
        Schematic outline of a fixed-wing airframe (fuselage, wing, tail), if any.
    to_scale
        Positions and diameters are the vehicle's own (an airframe file).
    inferred
        Positions were inferred from a mixer matrix (directions, not distances).
    notes
        Things worth saying under the picture (unused outputs, rotors without thrust, ...).
    """

    title: str
    subtitle: str
    kind: LayoutKind
    rotors: tuple[RotorGlyph, ...]
    surfaces: tuple[SurfaceGlyph, ...] = ()
    body: tuple[Polygon, ...] = ()
    to_scale: bool = False
    inferred: bool = False
    notes: tuple[str, ...] = field(default_factory=tuple)

    def extent(self) -> tuple[float, float, float, float]:
        """``(xmin, xmax, ymin, ymax)`` of everything drawn, page coordinates."""
        xs: list[float] = [0.0]
        ys: list[float] = [0.0]
        for r in self.rotors:
            rad = r.diameter_m / 2
            xs += [r.centre[0] - rad, r.centre[0] + rad]
            ys += [r.centre[1] - rad, r.centre[1] + rad]
            tip = r.tilt_tip
            if tip is not None:
                xs.append(tip[0])
                ys.append(tip[1])
        for poly in [*self.body, *(p for s in self.surfaces for p in s.outlines)]:
            xs += [p[0] for p in poly]
            ys += [p[1] for p in poly]
        return min(xs), max(xs), min(ys), max(ys)
