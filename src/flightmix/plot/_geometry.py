"""What a top view shows: where each rotor and surface is, how it spins, what it is wired to.

Pure geometry (numpy only, no matplotlib): :func:`canned_layout`, :func:`params_layout`,
:func:`table_layout` and :func:`airframe_layout` turn a canned mixer, a parameter set, a mixer
table or an airframe into a :class:`Layout` that :mod:`flightmix.plot._draw` renders. The
layout's pieces are in :mod:`flightmix.plot._glyphs` (re-exported here), the servos on a
schematic aircraft in :mod:`flightmix.plot._surfaces`.

Conventions
-----------
- Top view, nose up. Body axes are NED (x forward, y right, z down). **Page coordinates**
  ``(X, Y)`` are ``(y, x)``: body y (right) is right on the page, body x (forward) is up.
  Seen from above, a rotation from x to y (about +z, down) is clockwise on the page, so a rotor
  spinning counter-clockwise seen from above turns counter-clockwise on the page.
- Angles of the canned layouts are measured from the nose, clockwise positive (as in the user
  guide). A rotor is labelled as everywhere in flightmix: its airframe name, else ``rotor{i}``
  with ``i`` its index in the rotor list (airframe, canned layout or inferred), and its board
  output (``rotor0 (out 0)``, ``front_right (out 2)``). Artist ids (``gid``) keep the motor
  number ``M{output + 1}``.
- A coaxial pair (two rotors at the same x, y) is drawn side by side: the two discs are moved
  apart across the arm, by half a diameter each, and joined by a short bar to the true position.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from flightmix.analysis import Spin, Vector, infer_rotors
from flightmix.errors import ArgumentTypeError, one_line
from flightmix.firmware import FIXED_WING_IDS, LAYOUTS, MixerTable, OutputType, canned_mixer
from flightmix.model import INPUT_LABELS, actuator_columns
from flightmix.model import table_effectiveness as mixer_effectiveness
from flightmix.plot import PlotError
from flightmix.plot._glyphs import LABEL_CHARS as LABEL_CHARS
from flightmix.plot._glyphs import NOMINAL_ARM_M as NOMINAL_ARM_M
from flightmix.plot._glyphs import NOMINAL_PROP_M as NOMINAL_PROP_M
from flightmix.plot._glyphs import NOMINAL_SPAN_M as NOMINAL_SPAN_M
from flightmix.plot._glyphs import Coaxial as Coaxial
from flightmix.plot._glyphs import Layout as Layout
from flightmix.plot._glyphs import LayoutKind as LayoutKind
from flightmix.plot._glyphs import Point as Point
from flightmix.plot._glyphs import Polygon as Polygon
from flightmix.plot._glyphs import RotorGlyph as RotorGlyph
from flightmix.plot._glyphs import SurfaceGlyph as SurfaceGlyph
from flightmix.plot._glyphs import to_page as to_page
from flightmix.plot._surfaces import SurfaceSpec, place_surfaces
from flightmix.plot._surfaces import classify_surface as classify_surface


# -- effectiveness of a mixing matrix ----------------------------------------------------------
def mixing_text(table: MixerTable, output: int) -> str:
    """``out1 = -0.5 Qy + 0.5 Qz``: the inputs that drive ``output`` and their gains.

    >>> mixing_text(canned_mixer("vtail"), 1)
    'out1 = -0.5 Qy + 0.5 Qz'
    """
    terms = []
    for a in range(6):
        g = float(table.matrix[a, output])
        if abs(g) > 1e-6:
            terms.append((g, INPUT_LABELS[a]))
    if not terms:
        return f"out{output} = 0"
    text = " ".join(f"{'-' if g < 0 else '+'} {abs(g):.3g} {name}" for g, name in terms)
    text = text[2:] if text.startswith("+ ") else "-" + text[2:]
    return f"out{output} = {text}"


# -- canned mixers -----------------------------------------------------------------------------
def canned_layout(
    name_or_id: str | int, *, arm_m: float = NOMINAL_ARM_M, title: str | None = None
) -> Layout:
    """The top view of a canned mixer with a nominal geometry.

    Multirotors (ids 1..8): rotors on a ring of radius ``arm_m`` at the angles and spins of
    :data:`flightmix.firmware.LAYOUTS`, propellers as large as fit (at most 10 inch).
    ESC calibration (0): ten motors on a ring, no spin (every output is throttle). Fixed wing (9)
    and inverted V-tail (10): a schematic aircraft with the surfaces and the throttle motor.

    Parameters
    ----------
    name_or_id
        A canned mixer name or id (see :func:`flightmix.canned_mixer`).
    arm_m
        Nominal arm length (m).
    title
        Title to use instead of ``"quad_x (canned mixer 2)"``.
    """
    table = canned_mixer(name_or_id)
    head = title or f"{table.name} (canned mixer {table.id})"
    if table.id in FIXED_WING_IDS:
        return _fixed_wing_layout(table, head)
    if table.id == 0:
        n = len(table.output_types)
        diameter = _fit_diameter(n, arm_m)
        rotors = tuple(
            _rotor(i, _ring_position(arm_m, 360.0 * i / n), None, diameter, index=i)
            for i in range(n)
        )
        return Layout(
            head,
            "every output is the throttle (Fz): no geometry, no spin",
            "esc_calibration",
            rotors,
            notes=("ESC calibration drives all ten outputs together; it is not a vehicle",),
        )
    ring = LAYOUTS[table.id]
    coaxial = any(r.coaxial_upper is not None for r in ring)
    n_positions = len(ring) // 2 if coaxial else len(ring)
    diameter = _fit_diameter(n_positions, arm_m, coaxial=coaxial)
    rotors_list = []
    for k, r in enumerate(ring):
        pos = _ring_position(arm_m, r.angle_deg)
        coax: Coaxial | None = None
        if r.coaxial_upper is not None:
            coax = "upper" if r.coaxial_upper else "lower"
            pos = (pos[0], pos[1], -0.02 if r.coaxial_upper else 0.02)
        spin: Spin = "CCW" if r.spin == "CCW" else "CW"
        rotors_list.append(_rotor(r.output, pos, spin, diameter, coaxial=coax, index=k))
    return Layout(
        head,
        f"nominal geometry: {arm_m:g} m arms; top view, nose up",
        "multirotor",
        _side_by_side(tuple(rotors_list)),
    )


def _ring_position(arm_m: float, angle_deg: float) -> Vector:
    a = math.radians(angle_deg)
    return (round(arm_m * math.cos(a), 12), round(arm_m * math.sin(a), 12), 0.0)


def _fit_diameter(n_positions: int, arm_m: float, *, coaxial: bool = False) -> float:
    """A propeller diameter that fits ``n_positions`` rotors on a ring without overlapping."""
    chord = 2 * arm_m * math.sin(math.pi / max(n_positions, 2))
    fit = chord * (0.42 if coaxial else 0.8)
    return round(min(NOMINAL_PROP_M, fit, 0.9 * arm_m), 3)


def _rotor(
    output: int,
    position: Vector,
    spin: Spin | None,
    diameter: float,
    *,
    axis: Vector = (0.0, 0.0, -1.0),
    coaxial: Coaxial | None = None,
    role: str = "",
    index: int = 0,
    name: str | None = None,
) -> RotorGlyph:
    shown = one_line(name, LABEL_CHARS) if name else f"rotor{index}"
    extra = [x for x in (coaxial if coaxial in ("upper", "lower") else None, role) if x]
    label = f"{shown} ({', '.join([f'out {output}', *extra])})"
    return RotorGlyph(
        number=output + 1,
        output=output,
        position_m=position,
        centre=to_page(position[0], position[1]),
        axis=axis,
        spin=spin,
        diameter_m=diameter,
        coaxial=coaxial,
        label=label,
    )


def _side_by_side(rotors: tuple[RotorGlyph, ...], tol_m: float = 1e-3) -> tuple[RotorGlyph, ...]:
    """Move the discs of rotors sharing an x, y position apart, across the arm.

    Rotors at the same place are sorted upper first (smaller z, NED); the first is moved to the
    left of the arm as seen from the centre, the next to the right, each by half a diameter.
    Single rotors are unchanged. Groups of more than two are fanned out the same way.
    """
    groups: list[list[int]] = []
    for i, r in enumerate(rotors):
        for g in groups:
            other = rotors[g[0]]
            if math.dist(other.position_m[:2], r.position_m[:2]) < tol_m:
                g.append(i)
                break
        else:
            groups.append([i])
    out = list(rotors)
    for g in groups:
        if len(g) < 2:
            continue
        g.sort(key=lambda i: (rotors[i].position_m[2], rotors[i].output))
        cx, cy = rotors[g[0]].true_centre
        radial = math.hypot(cx, cy)
        ux, uy = (cx / radial, cy / radial) if radial > 1e-9 else (0.0, 1.0)
        tx, ty = -uy, ux  # 90 degrees counter-clockwise from the arm: the left side
        for k, i in enumerate(g):
            r = rotors[i]
            shift = ((len(g) - 1) / 2 - k) * r.diameter_m  # first to the left (+t), then right
            coax: Coaxial | None = r.coaxial
            if coax is None:
                coax = "pair"
            out[i] = RotorGlyph(
                r.number,
                r.output,
                r.position_m,
                (cx + tx * shift, cy + ty * shift),
                r.axis,
                r.spin,
                r.diameter_m,
                coax,
                r.label,
            )
    return tuple(out)


# -- fixed wing ----------------------------------------------------------------------------------
_CANNED_SURFACE_NAMES = {0: "aileron", 1: "elevator", 2: "rudder"}


def _fixed_wing_layout(table: MixerTable, head: str) -> Layout:
    cols = actuator_columns(table)
    e = mixer_effectiveness(table, cols)
    span = NOMINAL_SPAN_M
    specs = []
    for k, out in enumerate(cols):
        if table.output_types[out] != OutputType.SERVO:
            continue
        q = (float(e[3, k]), float(e[4, k]), float(e[5, k]))
        name = _CANNED_SURFACE_NAMES.get(out, "servo")
        if table.id == 10 and out in (1, 2):
            name = "ruddervator"
        specs.append(SurfaceSpec(name, out, q, mixing_text(table, out)))
    surfaces, body, notes = place_surfaces(specs, span=span, inverted_v=table.id == 10)
    rotors: list[RotorGlyph] = []
    for out in cols:
        if table.output_types[out] == OutputType.MOTOR:
            pos = (0.42 * span, 0.0, 0.0)
            rotors.append(
                _rotor(
                    out,
                    pos,
                    None,
                    0.25 * span,
                    axis=(1.0, 0.0, 0.0),
                    role="throttle",
                    index=len(rotors),
                )
            )
    unused = [i for i in range(5) if table.output_types[i] == OutputType.AUX]
    notes = (
        *notes,
        *(f"out {i} is unused (AUX)" for i in unused),
        "throttle: " + mixing_text(table, 4),
    )
    return Layout(
        head,
        "schematic aircraft (not to scale); top view, nose up",
        "fixedwing",
        tuple(rotors),
        surfaces,
        body,
        notes=notes,
    )


# -- a custom mixer: layout inferred from the matrix ----------------------------------------------
#: Inferred hub distances (m) believed as lengths: outside this range a "physical" matrix is
#: not in newtons and newton-metres after all, and the layout falls back to the nominal size.
PHYSICAL_REACH_M = (0.01, 50.0)


def table_layout(
    table: MixerTable,
    *,
    title: str | None = None,
    physical: bool = False,
    prop_diameter_m: float | None = None,
    name: str | None = None,
) -> Layout:
    """The top view of a custom mixer, its rotors inferred from the matrix.

    Positions come from :func:`infer_rotors`. For a normalised matrix (``USE_MOTOR_PARAM = 0``)
    they are scaled so that the farthest rotor sits at :data:`NOMINAL_ARM_M`: the directions
    and the ratios of the distances are the matrix's, the overall size is not (a normalised
    matrix has no length unit). With ``physical`` (``USE_MOTOR_PARAM = 1``: the matrix maps
    newtons and newton-metres to rotor speed squared) the inferred positions are metres and
    are drawn to scale, with propellers of ``prop_diameter_m`` (the board's PROP_DIAMETER);
    only the part of each position perpendicular to its thrust axis can be recovered. Servo
    outputs are placed on a schematic aircraft by the torque they make (:func:`place_surfaces`).

    Raises
    ------
    PlotError
        The mixer drives no motor or servo, or its matrix is zero for all of them: there is
        nothing to draw (``name`` prefixes the message).
    """
    head = title or f"{table.name} mixer (id {table.id})"
    _require_drawable(table, name)
    inferred = infer_rotors(table)
    reach = max((math.hypot(r.position[0], r.position[1]) for r in inferred), default=0.0)
    to_scale = physical and PHYSICAL_REACH_M[0] <= reach <= PHYSICAL_REACH_M[1]
    rotors, diameter, drawn_reach = _inferred_rotors(inferred, reach, to_scale, prop_diameter_m)
    notes = _inference_notes(inferred)
    specs = _servo_specs(table)
    if to_scale:
        span = max(NOMINAL_SPAN_M, 2.2 * (drawn_reach + diameter / 2))
    else:
        span = max(2.6 * NOMINAL_ARM_M, NOMINAL_SPAN_M) if rotors else NOMINAL_SPAN_M
    surfaces, body, surface_notes = place_surfaces(specs, span=span, inverted_v=True)
    if to_scale:
        sub = (
            "to scale (m): rotors inferred from the physical mixer matrix (USE_MOTOR_PARAM = 1), "
            "propellers of PROP_DIAMETER"
        )
    else:
        sub = "rotor positions inferred from the mixer matrix: directions, not distances"
        if physical and rotors:
            notes.append(
                f"USE_MOTOR_PARAM = 1, but the inferred hub distances ({reach:.3g}) are not "
                "plausible metres: drawn at a nominal size"
            )
    return Layout(
        head,
        sub,
        "multirotor" if rotors or not surfaces else "fixedwing",
        rotors,
        surfaces,
        body,
        to_scale=to_scale,
        inferred=True,
        notes=(*notes, *surface_notes),
    )


class InferredRotor(Protocol):
    """What a layout reads of a rotor :func:`~flightmix.analysis.infer_rotors` inferred."""

    @property
    def output(self) -> int: ...
    @property
    def position(self) -> Vector: ...
    @property
    def axis(self) -> Vector: ...
    @property
    def spin(self) -> Spin | None: ...
    @property
    def thrust(self) -> float: ...


def _inferred_rotors(
    inferred: Sequence[InferredRotor],
    reach: float,
    to_scale: bool,
    prop_diameter_m: float | None,
) -> tuple[tuple[RotorGlyph, ...], float, float]:
    """The glyphs of the inferred rotors (farthest hub ``reach``), their diameter and the
    farthest hub as drawn (m): to scale, or moved to the nominal arm length."""
    # metres as inferred, or the farthest hub moved to the nominal arm length
    factor = 1.0 if to_scale else (NOMINAL_ARM_M / reach if reach > 0 else 0.0)
    positions: list[Vector] = [
        (r.position[0] * factor, r.position[1] * factor, r.position[2] * factor) for r in inferred
    ]
    drawn_reach = reach * factor
    tol = 4e-3 * drawn_reach if drawn_reach > 0 else 1e-3  # 1 mm on the nominal 0.25 m arms
    distinct: list[tuple[float, float]] = []
    for p in positions:
        if all(math.dist(p[:2], d) > tol for d in distinct):
            distinct.append(p[:2])
    gaps = [math.dist(a, b) for i, a in enumerate(distinct) for b in distinct[i + 1 :]]
    coaxial = len(distinct) < len(positions)
    if to_scale and prop_diameter_m is not None and prop_diameter_m > 0:
        diameter = float(prop_diameter_m)
    else:
        scale = reach if to_scale else NOMINAL_ARM_M
        gap = min(gaps, default=4.0 * scale)
        diameter = min(NOMINAL_PROP_M * scale / NOMINAL_ARM_M, (0.42 if coaxial else 0.8) * gap)
        diameter = max(diameter, 0.2 * scale)
        diameter = diameter if to_scale else round(diameter, 3)
    rotors = _side_by_side(
        tuple(
            _rotor(r.output, p, r.spin, diameter, axis=r.axis, index=k)
            for k, (r, p) in enumerate(zip(inferred, positions, strict=True))
        ),
        tol_m=tol,
    )
    return rotors, diameter, drawn_reach


def _inference_notes(inferred: Sequence[InferredRotor]) -> list[str]:
    """What the matrix does not say about the inferred rotors (position, spin)."""
    notes = [
        f"rotor{k} (out {r.output}): no thrust in the matrix, position unknown"
        for k, r in enumerate(inferred)
        if r.thrust == 0.0
    ]
    notes += [
        f"rotor{k} (out {r.output}): no drag torque in the matrix, spin unknown"
        for k, r in enumerate(inferred)
        if r.thrust > 0.0 and r.spin is None
    ]
    return notes


def _servo_specs(table: MixerTable) -> list[SurfaceSpec]:
    """The servo outputs of ``table`` with the torque each makes per unit command."""
    cols = actuator_columns(table)
    e = mixer_effectiveness(table, cols)
    return [
        SurfaceSpec(
            "servo",
            col,
            (float(e[3, k]), float(e[4, k]), float(e[5, k])),
            mixing_text(table, col),
        )
        for k, col in enumerate(cols)
        if table.output_types[col] == OutputType.SERVO
    ]


def _require_drawable(table: MixerTable, name: str | None) -> None:
    """Raise :class:`PlotError` when ``table`` drives no actuator, or drives them with zeros."""
    prefix = f"{name}: " if name else ""
    cols = actuator_columns(table)
    if not cols:
        raise PlotError(
            f"{prefix}the mixer drives no motor or servo (every output type is AUX or GPIO): "
            "nothing to draw"
        )
    gains = np.asarray(table.matrix, dtype=np.float64)[:6, cols]
    if not np.any(np.abs(gains) > 0.0):
        outs = ", ".join(f"out{c}" for c in cols)
        raise PlotError(
            f"{prefix}the mixer matrix is zero for every motor and servo ({outs}): nothing to draw"
        )


def params_layout(params: object, *, name: str = "parameters") -> Layout:
    """The top view of the primary mixer of a parameter set.

    A canned PRIMARY_MIXER is drawn with its canned layout (:func:`canned_layout`); a custom
    one (11) with rotors inferred from ``PRI_MIXER_a_b`` (:func:`table_layout`).

    Parameters
    ----------
    params
        A :class:`~flightmix.ParamSet` or a mapping name -> value.
    name
        What to call it in the title (the file name).

    Raises
    ------
    PlotError
        PRIMARY_MIXER is not a valid mixer (the firmware mixes nothing).
    """
    from flightmix.firmware import Mixer

    mixer = params if isinstance(params, Mixer) else Mixer(params)  # type: ignore[arg-type]
    table = mixer.primary
    if table is None:
        raise PlotError(
            f"{name}: PRIMARY_MIXER = {mixer.params.int_value('PRIMARY_MIXER')} is not a valid "
            "mixer: the firmware mixes nothing, there is nothing to draw"
        )
    if table.id < 11:
        return canned_layout(table.id, title=f"{name}: {table.name} (PRIMARY_MIXER = {table.id})")
    physical = (
        mixer.params.int_value("USE_MOTOR_PARAM") != 0 and mixer.params.int_value("FIXED_WING") == 0
    )
    return table_layout(
        table,
        title=f"{name}: custom mixer (PRIMARY_MIXER = 11)",
        physical=physical,
        prop_diameter_m=mixer.params.float_value("PROP_DIAMETER"),
        name=name,
    )


# -- an airframe ----------------------------------------------------------------------------------
def airframe_layout(airframe: object, *, title: str | None = None) -> Layout:
    """The top view of an airframe, to scale: rotor positions, propeller diameters and thrust
    axes as given; coaxial rotors (same x, y) side by side, upper first; surfaces placed on a
    schematic aircraft by the torque they make (an airframe gives surfaces no position).

    Parameters
    ----------
    airframe
        A :class:`flightmix.model.Airframe`.
    title
        Title to use instead of the airframe's name.
    """
    from flightmix.model import Airframe

    if not isinstance(airframe, Airframe):
        raise ArgumentTypeError(f"airframe: expected an Airframe, got {type(airframe).__name__}")
    rotors: list[RotorGlyph] = []
    for i, r in enumerate(airframe.rotors):
        d = airframe.rotor_propeller(i).diameter_m
        pos = (float(r.position_m[0]), float(r.position_m[1]), float(r.position_m[2]))
        axis = tuple(float(a) for a in r.axis)
        n = math.sqrt(sum(a * a for a in axis)) or 1.0
        unit: Vector = (axis[0] / n, axis[1] / n, axis[2] / n)
        rotors.append(_rotor(r.output, pos, r.spin, d, axis=unit, index=i, name=r.name))
    coax = _coaxial_roles(rotors)
    glyphs = _side_by_side(tuple(coax))
    reach = max((math.hypot(*r.true_centre) + r.diameter_m / 2 for r in glyphs), default=0.0)
    span = max(NOMINAL_SPAN_M, 2.2 * reach) if glyphs else NOMINAL_SPAN_M
    specs = [
        SurfaceSpec(
            s.name,
            s.output,
            (float(s.torque_per_unit[0]), float(s.torque_per_unit[1]), float(s.torque_per_unit[2])),
            "Q per unit = ({:+.3g}, {:+.3g}, {:+.3g}) N m".format(*s.torque_per_unit),
        )
        for s in airframe.surfaces
    ]
    surfaces, body, notes = place_surfaces(specs, span=span, inverted_v=True)
    lifts = any(abs(r.axis[2]) > 0.5 for r in glyphs)  # rotors that mostly lift, up or down
    kind: LayoutKind = "multirotor" if lifts else "fixedwing"
    sub = "to scale (m); top view, nose up"
    if surfaces:
        sub += "; surfaces placed schematically by the torque they make"
    return Layout(
        title or f"{airframe.name} (airframe)",
        sub,
        kind,
        glyphs,
        surfaces,
        body,
        to_scale=True,
        notes=notes,
    )


def _coaxial_roles(rotors: list[RotorGlyph], tol_m: float = 1e-3) -> list[RotorGlyph]:
    """Mark rotors sharing x, y as ``upper``/``lower`` (by z, NED: smaller z is higher)."""
    out = list(rotors)
    for i, r in enumerate(rotors):
        mates = [
            o
            for o in rotors
            if o is not r and math.dist(o.position_m[:2], r.position_m[:2]) < tol_m
        ]
        if not mates:
            continue
        if all(abs(o.position_m[2] - r.position_m[2]) < tol_m for o in mates):
            role: Coaxial = "pair"
        else:
            role = "upper" if all(r.position_m[2] < o.position_m[2] for o in mates) else "lower"
        label = r.label[:-1] + f", {role})" if role != "pair" else r.label
        out[i] = RotorGlyph(
            r.number, r.output, r.position_m, r.centre, r.axis, r.spin, r.diameter_m, role, label
        )
    return out
