"""Matplotlib drawing of a :class:`~flightmix.plot._geometry.Layout` and an authority set.

A thin layer: every number comes from :mod:`flightmix.plot._geometry` and
:mod:`flightmix.analysis._authority`. matplotlib is imported inside the functions only, and figures
are made without ``pyplot`` on the Agg canvas (no display, no global state).

What a drawing holds for checking without pixels: :class:`Drawing` keeps the figure and, per
rotor, the artists drawn for it (disc, label, spin arc and arrow head, tilt arrow); every artist
also carries a ``gid``: ``rotor:M1``, ``label:M1``, ``spin:M1:CCW`` (the direction drawn, as seen
from above), ``tilt:M1``, ``surface:out0``, ``surface-label:out0``, ``nose``, ``authority:01``.
"""

from __future__ import annotations

import io
import math
import textwrap
import warnings
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import Authority, Spin
from flightmix.errors import one_line
from flightmix.plot import PlotError, PlotUnavailableError
from flightmix.plot._authority_panels import draw_authority
from flightmix.plot._geometry import Layout, RotorGlyph, SurfaceGlyph
from flightmix.plot._rotor_marks import label_groups, seen_from, spin_arc

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

    from flightmix.plot._source import PlotSource

#: Colours of the spins (seen from above) and of a rotor whose spin the mixer does not set.
SPIN_COLOURS: dict[str | None, str] = {"CCW": "#1f77b4", "CW": "#d62728", None: "#7f7f7f"}
#: Colour of the tilted-thrust arrows.
TILT_COLOUR = "#2ca02c"
#: Colours of the surfaces by role.
SURFACE_COLOURS: dict[str, str] = {
    "aileron": "#9467bd",
    "elevon": "#bcbd22",
    "elevator": "#8c564b",
    "rudder": "#e377c2",
    "ruddervator": "#17becf",
    "servo": "#7f7f7f",
}
#: Output formats ``flightmix plot`` writes, by file suffix.
FORMATS: dict[str, str] = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: Resolution of PNG output (dots per inch).
DEFAULT_DPI = 100.0


def require_matplotlib() -> None:
    """Raise :class:`PlotUnavailableError` (one line) if matplotlib cannot be imported."""
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise PlotUnavailableError(
            "pictures need matplotlib: install flightmix[plot] (pip install 'flightmix[plot]')"
        ) from None


@dataclass(frozen=True, eq=False)
class DrawnRotor:
    """The artists drawn for one rotor, with the geometry they were drawn from.

    ``arc`` (a ``Line2D``) holds the spin arrow's points in data coordinates, in the order they
    are drawn, and ``head`` (an ``Annotation``) the arrow head at its last point; both are
    ``None`` when the spin is not drawn (not set, or the rotor is seen edge-on).
    """

    glyph: RotorGlyph
    disc: Any
    label: Any
    arc: Any | None
    head: Any | None
    tilt: Any | None

    @property
    def number(self) -> int:
        """Motor number (1-based)."""
        return self.glyph.number

    @property
    def label_text(self) -> str:
        """The label drawn (``rotor0 (out 0)``)."""
        return str(self.label.get_text())

    @property
    def drawn_spin(self) -> Spin | None:
        """The turning sense of the drawn arc (``CCW`` on the page is CCW seen from above)."""
        if self.arc is None:
            return None
        return turning(np.asarray(self.arc.get_xydata()), self.glyph.centre)


@dataclass(frozen=True, eq=False)
class DrawnSurface:
    """The artists drawn for one surface: its patches and its label."""

    glyph: SurfaceGlyph
    patches: tuple[Any, ...]
    label: Any


@dataclass(frozen=True, eq=False)
class Drawing:
    """A rendered picture and what is in it.

    Attributes
    ----------
    figure
        The ``matplotlib.figure.Figure`` (on an Agg canvas).
    layout
        What was drawn.
    top
        The top-view axes.
    rotors, surfaces
        The drawn actuators, in the layout's order.
    nose
        The nose marker (an ``Annotation`` whose text is ``nose``).
    legend
        The spin legend.
    authority
        The authority set drawn, if asked for, and its axes (roll-pitch, roll-yaw, pitch-yaw).
    """

    figure: Figure
    layout: Layout
    top: Axes
    rotors: tuple[DrawnRotor, ...]
    surfaces: tuple[DrawnSurface, ...]
    nose: Any
    legend: Any
    authority: Authority | None = None
    authority_axes: tuple[Axes, ...] = ()

    def savefig(self, fmt: str = "png", dpi: float = DEFAULT_DPI) -> bytes:
        """The picture as bytes (``png``, ``svg`` or ``pdf``)."""
        return figure_bytes(self.figure, fmt, dpi)


def turning(points: NDArray[np.floating], centre: Sequence[float]) -> Spin:
    """``CCW`` if ``points`` go counter-clockwise around ``centre`` (page coordinates).

    >>> turning(np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]), (0.0, 0.0))
    'CCW'
    """
    p = np.asarray(points, dtype=np.float64) - np.asarray(centre, dtype=np.float64)
    cross = p[:-1, 0] * p[1:, 1] - p[:-1, 1] * p[1:, 0]
    return "CCW" if float(cross.sum()) > 0 else "CW"


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure on an Agg canvas, outside ``pyplot``."""
    require_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def figure_bytes(fig: Figure, fmt: str = "png", dpi: float = DEFAULT_DPI) -> bytes:
    """``fig`` saved to memory as ``fmt`` (``png``, ``svg``, ``pdf``)."""
    if fmt not in FORMATS.values():
        raise PlotError(f"unknown picture format {fmt!r}: expected png, svg or pdf")
    # Constrained layout settles in two passes when an equal-aspect axes changes its tick
    # labels; without the first, a y label can end up outside the figure.
    buf = io.BytesIO()
    metadata: dict[str, Any] = {"Software": None} if fmt == "png" else {}
    if fmt == "svg":
        metadata = {"Date": None}
    with warnings.catch_warnings():
        # Text too wide for the figure makes matplotlib give up the layout with a warning the
        # user cannot act on; the picture is written all the same (labels are kept short).
        warnings.filterwarnings("ignore", "constrained_layout not applied", UserWarning)
        fig.draw_without_rendering()
        fig.savefig(buf, format=fmt, dpi=dpi, metadata=metadata)
    return buf.getvalue()


def render(source: PlotSource, *, with_authority: bool = False, directions: int = 180) -> Drawing:
    """Draw ``source``: the top view, and with ``with_authority`` the torque authority below it.

    Parameters
    ----------
    source
        What to draw (:func:`flightmix.plot.load_source`).
    with_authority
        Add the three authority panels (roll-pitch, roll-yaw, pitch-yaw).
    directions
        Directions swept per authority panel.
    """
    auth = source.authority(directions) if with_authority else None
    return render_layout(source.layout, auth)


def render_layout(layout: Layout, auth: Authority | None = None) -> Drawing:
    """Draw a layout (and an authority set, if given) into a new figure."""
    left, right, bottom, top_y = view_limits(layout)
    aspect = min(max((top_y - bottom) / (right - left), 0.5), 1.4)
    legend_h = 0.55
    if auth is None:
        top_h = 7.6 * aspect + 0.9
        fig = new_figure(8.0, top_h + legend_h)
        grid = fig.add_gridspec(2, 1, height_ratios=[top_h, legend_h])
        top = fig.add_subplot(grid[0, 0])
        legend_ax = fig.add_subplot(grid[1, 0])
        panels: tuple[Axes, ...] = ()
    else:
        top_h = 9.8 * aspect + 0.9
        auth_legend_h = 0.35
        fig = new_figure(10.5, top_h + legend_h + 3.9 + auth_legend_h)
        grid = fig.add_gridspec(4, 3, height_ratios=[top_h, legend_h, 3.9, auth_legend_h])
        top = fig.add_subplot(grid[0, :])
        legend_ax = fig.add_subplot(grid[1, :])
        panels = tuple(fig.add_subplot(grid[2, i]) for i in range(3))
        auth_legend_ax = fig.add_subplot(grid[3, :])
    rotors, surfaces, nose, legend = draw_top_view(top, layout, legend_ax=legend_ax)
    if auth is not None:
        draw_authority(panels, auth, legend_ax=auth_legend_ax)
    return Drawing(fig, layout, top, rotors, surfaces, nose, legend, auth, panels)


# -- top view -------------------------------------------------------------------------------------
def draw_top_view(
    ax: Axes, layout: Layout, *, legend_ax: Axes | None = None
) -> tuple[tuple[DrawnRotor, ...], tuple[DrawnSurface, ...], Any, Any]:
    """Draw ``layout`` on ``ax``; return the drawn rotors, surfaces, nose marker and legend.

    The legend goes into ``legend_ax`` (an axes of its own, turned off), else into ``ax``.
    """
    from matplotlib.patches import Polygon as PolygonPatch

    xmin, xmax, ymin, ymax = layout.extent()
    size = max(xmax - xmin, ymax - ymin, 1e-3)
    pad = 0.035 * size
    for poly in layout.body:
        ax.add_patch(
            PolygonPatch(
                poly, closed=True, facecolor="#e8e8e8", edgecolor="#555555", lw=1.0, zorder=1
            )
        )
    if layout.kind != "fixedwing" and layout.rotors:
        _draw_frame(ax, layout)
    surfaces = tuple(_draw_surface(ax, s, pad) for s in layout.surfaces)
    rotors = _draw_rotors(ax, layout.rotors, nose_prop=layout.kind == "fixedwing")
    nose = _draw_nose(ax, layout, size)
    ax.set_aspect("equal", adjustable="box")
    left, right, bottom, top = view_limits(layout)
    ax.set_xlim(left, right)
    ax.set_ylim(bottom, top)
    if layout.to_scale:
        ax.set_xlabel("y (m), right", fontsize=9)
        ax.set_ylabel("x (m), forward", fontsize=9)
        ax.grid(True, color="#eeeeee", zorder=0)
    else:
        ax.set_xticks([])
        ax.set_yticks([])
    if layout.notes:
        ax.text(
            0.01,
            0.01,
            "\n".join(_note_lines(layout)),
            transform=ax.transAxes,
            fontsize=7.5,
            va="bottom",
            ha="left",
            color="#444444",
            zorder=9,
            gid="notes",
        )
    # Names come from file names: escape what matplotlib cannot draw (bytes that are not UTF-8,
    # control characters), as every message does.
    # The subtitle is wrapped to the figure's width (a parameter file's says where the rotors
    # came from, in a long sentence), never cut.
    width = max(40, int(11.0 * ax.get_window_extent().width / ax.figure.dpi))  # per inch
    sub = "\n".join(textwrap.wrap(one_line(layout.subtitle, 400), width))
    ax.set_title(f"{one_line(layout.title, 200)}\n{sub}", fontsize=10.5)
    legend = _draw_legend(ax, layout, legend_ax)
    return rotors, surfaces, nose, legend


def view_limits(layout: Layout) -> tuple[float, float, float, float]:
    """Axes limits of the top view: the drawing plus room for labels and the nose marker."""
    xmin, xmax, ymin, ymax = layout.extent()
    size = max(xmax - xmin, ymax - ymin, 1e-3)
    margin = 0.42 * size
    below = 0.12 * size + 0.045 * size * len(_note_lines(layout))
    return xmin - margin, xmax + margin, ymin - below, ymax + 0.3 * size


def _note_lines(layout: Layout) -> list[str]:
    """The layout's notes wrapped for the bottom of the top view."""
    return [
        line for note in layout.notes for line in textwrap.wrap(note, 110, subsequent_indent="  ")
    ]


def _draw_frame(ax: Axes, layout: Layout) -> None:
    """Arms from the centre to each hub, and a small centre plate."""
    from matplotlib.patches import Circle

    reach = 0.0
    for r in layout.rotors:
        hub = r.true_centre
        reach = max(reach, math.hypot(*hub))
        ax.plot(
            [0.0, hub[0]], [0.0, hub[1]], color="#444444", lw=3.0, zorder=2, solid_capstyle="round"
        )
        if r.centre != hub:
            ax.plot([hub[0], r.centre[0]], [hub[1], r.centre[1]], color="#444444", lw=1.5, zorder=2)
    plate = max(0.12 * reach, 0.02)
    ax.add_patch(Circle((0.0, 0.0), plate, facecolor="#cccccc", edgecolor="#444444", zorder=3))


def _draw_rotors(
    ax: Axes, rotors: Sequence[RotorGlyph], *, nose_prop: bool = False
) -> tuple[DrawnRotor, ...]:
    """Draw each rotor: its disc, spin arrow, tilt arrow and label (in that order)."""
    drawn = []
    groups = label_groups(rotors, nose_prop=nose_prop)
    for idx, r in enumerate(rotors):
        colour = SPIN_COLOURS[r.apparent_spin]
        squash = max(abs(r.axis[2]), 0.06)
        disc = _draw_disc(ax, r, colour, squash)
        arc, head = _draw_spin(ax, r, colour, squash)
        tilt = _draw_tilt(ax, r)
        label = _draw_label(ax, r, groups[idx], squash)
        drawn.append(DrawnRotor(r, disc, label, arc, head, tilt))
    return tuple(drawn)


def _draw_disc(ax: Axes, r: RotorGlyph, colour: str, squash: float) -> Any:
    """The rotor's disc (filled, returned) and its outline (dashed for a lower coaxial one),
    squashed to ``squash`` of its diameter along a tilt."""
    from matplotlib.patches import Ellipse

    axp = np.asarray(r.axis_page, dtype=np.float64)
    horizontal = float(np.hypot(*axp))
    angle = math.degrees(math.atan2(axp[1], axp[0])) if horizontal > 1e-6 else 0.0
    disc = Ellipse(
        r.centre,
        r.diameter_m * squash,
        r.diameter_m,
        angle=angle,
        facecolor=colour,
        edgecolor=colour,
        alpha=0.25,
        lw=1.5,
        zorder=4,
        gid=f"rotor:M{r.number}",
    )
    ax.add_patch(disc)
    ax.add_patch(
        Ellipse(
            r.centre,
            r.diameter_m * squash,
            r.diameter_m,
            angle=angle,
            fill=False,
            edgecolor=colour,
            lw=1.5,
            zorder=5,
            linestyle="--" if r.coaxial == "lower" else "-",
        )
    )
    return disc


def _draw_spin(ax: Axes, r: RotorGlyph, colour: str, squash: float) -> tuple[Any, Any]:
    """The spin arrow (arc, head), or ``(None, None)``: no spin, or the rotor seen edge-on."""
    spin = r.apparent_spin
    if spin is None or squash < 0.3:
        return None, None
    pts = spin_arc(r, spin)
    (arc,) = ax.plot(
        pts[:, 0], pts[:, 1], color=colour, lw=2.0, zorder=6, gid=f"spin:M{r.number}:{spin}"
    )
    head = ax.annotate(
        "",
        xy=tuple(pts[-1]),
        xytext=tuple(pts[-3]),
        arrowprops={
            "arrowstyle": "-|>",
            "color": colour,
            "lw": 2.0,
            "mutation_scale": 14,
            "shrinkA": 0,
            "shrinkB": 0,
        },
        zorder=6,
        gid=f"spin-head:M{r.number}",
    )
    return arc, head


def _draw_tilt(ax: Axes, r: RotorGlyph) -> Any | None:
    """The tilted thrust's arrow (``None`` for an upright rotor), with ``thrust`` written at
    its tip for a pusher or puller."""
    tip = r.tilt_tip
    if tip is None:
        return None
    unit_x = tip[0] - r.centre[0]
    tilt = ax.annotate(
        "",
        xy=tip,
        xytext=r.centre,
        arrowprops={
            "arrowstyle": "-|>",
            "color": TILT_COLOUR,
            "lw": 2.2,
            "mutation_scale": 14,
            "shrinkA": 0,
            "shrinkB": 0,
        },
        zorder=7,
        gid=f"tilt:M{r.number}",
    )
    if r.tilt_deg > 89.5:  # a pusher or puller: the arrow is its thrust
        ax.text(
            tip[0],
            tip[1],
            " thrust ",
            color=TILT_COLOUR,
            fontsize=8,
            ha="left" if unit_x >= 0 else "right",
            va="center",
            zorder=7,
            gid=f"tilt-label:M{r.number}",
        )
    return tilt


def _draw_label(
    ax: Axes,
    r: RotorGlyph,
    group: tuple[tuple[float, float], str, str, float],
    squash: float,
) -> Any:
    """The rotor's label where :func:`label_groups` put it, with its tilt, and the spin in
    words for a rotor seen edge-on."""
    anchor, ha, va, dy = group
    text = r.label
    if r.tilt_tip is not None and r.tilt_deg <= 89.5:
        # in the rotor's label, which sits clear of the others: labels at the arrow tips
        # of neighbouring rotors tilted towards each other overlapped
        text += f", tilted {r.tilt_deg:.0f}°"
    if r.spin is not None and squash < 0.3:
        text += f" ({r.spin} {seen_from(r.axis)})"
    return ax.annotate(
        text,
        xy=anchor,
        xytext=(0.0, dy),
        textcoords="offset points",
        ha=ha,
        va=va,
        fontsize=9,
        zorder=8,
        gid=f"label:M{r.number}",
    )


def _draw_surface(ax: Axes, s: SurfaceGlyph, pad: float) -> DrawnSurface:
    from matplotlib.patches import Polygon as PolygonPatch

    colour = SURFACE_COLOURS.get(s.role, SURFACE_COLOURS["servo"])
    patches = []
    for poly in s.outlines:
        p = PolygonPatch(
            poly,
            closed=True,
            facecolor=colour,
            edgecolor="#333333",
            lw=0.8,
            alpha=0.85,
            zorder=3,
            gid=f"surface:out{s.output}",
        )
        ax.add_patch(p)
        patches.append(p)
    first = np.asarray(s.outlines[0], dtype=np.float64)
    xs, ys = first[:, 0], first[:, 1]
    cy = float(ys.mean())
    if s.role == "rudder":
        anchor, ha, va = (float(xs.mean()), float(ys.min()) - pad), "center", "top"
    elif s.role == "elevator" or float(xs.mean()) >= 0:
        anchor, ha, va = (float(xs.max()) + pad, cy), "left", "center"
    else:
        anchor, ha, va = (float(xs.min()) - pad, cy), "right", "center"
    text = s.label + (f"\n{s.detail}" if s.detail else "")
    label = ax.text(
        *anchor, text, ha=ha, va=va, fontsize=8.5, zorder=8, gid=f"surface-label:out{s.output}"
    )
    return DrawnSurface(s, tuple(patches), label)


def _draw_nose(ax: Axes, layout: Layout, size: float) -> Any:
    """An upward arrow above the drawing, on the centreline, labelled ``nose``; returns the
    label (an ``Annotation`` anchored at ``(0, top of the drawing)``)."""
    from matplotlib.transforms import ScaledTranslation

    _, _, _, ymax = layout.extent()
    base = (0.0, ymax + 0.04 * size)
    inches = ax.figure.dpi_scale_trans
    head = ax.transData + ScaledTranslation(0.0, 46.0 / 72.0, inches)
    tail = ax.transData + ScaledTranslation(0.0, 16.0 / 72.0, inches)
    ax.annotate(
        "",
        xy=base,
        xycoords=head,
        xytext=base,
        textcoords=tail,
        arrowprops={
            "arrowstyle": "-|>",
            "color": "black",
            "lw": 2.0,
            "mutation_scale": 18,
            "shrinkA": 0,
            "shrinkB": 0,
        },
        gid="nose-arrow",
    )
    return ax.annotate(
        "nose",
        xy=base,
        xytext=(7.0, 31.0),
        textcoords="offset points",
        ha="left",
        va="center",
        fontsize=10,
        fontweight="bold",
        gid="nose",
    )


def _draw_legend(ax: Axes, layout: Layout, legend_ax: Axes | None) -> Any:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    spins = {r.apparent_spin for r in layout.rotors}
    handles: list[Any] = []
    for spin, text in (
        ("CCW", "CCW seen from above"),
        ("CW", "CW seen from above"),
        (None, "spin not set by the mixer"),
    ):
        if spin in spins:
            edge_on = any(r.apparent_spin == spin and abs(r.axis[2]) < 0.3 for r in layout.rotors)
            if spin is not None and edge_on:
                text += " (edge-on: from the thrust side)"
            handles.append(Patch(facecolor=SPIN_COLOURS[spin], alpha=0.5, label=text))
    if any(r.tilt_deg > 1.0 for r in layout.rotors):
        handles.append(
            Line2D([], [], color=TILT_COLOUR, lw=2.2, label="thrust axis tilt (top view)")
        )
    coaxial = {r.coaxial for r in layout.rotors} - {None}
    if coaxial & {"upper", "lower"}:
        handles.append(
            Patch(
                facecolor="white",
                edgecolor="#444444",
                label="coaxial pair, drawn side by side: upper solid rim, lower dashed",
            )
        )
    if "pair" in coaxial:
        handles.append(
            Patch(
                facecolor="white",
                edgecolor="#444444",
                label="coaxial pair, drawn side by side (which is upper: not known)",
            )
        )
    if legend_ax is not None:
        legend_ax.set_axis_off()
    if not handles:
        return None
    if legend_ax is None:
        return ax.legend(handles=handles, loc="upper right", fontsize=8)
    return legend_ax.legend(
        handles=handles, loc="center", fontsize=8, ncol=min(len(handles), 2), frameon=False
    )
