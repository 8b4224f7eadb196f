"""Drawing of ``flightmix authority --plot``: the attainable torque set at one thrust, in 3-D and
in its three axis planes, with the part each strategy delivers exactly.

The attainable set is exact (its vertices, from :mod:`flightmix.analysis._attainable`); a
strategy's part is the convex hull of the sampled torques it delivered exactly (its true region
is drawn convex: PX4's may have dents a hull fills). The sections are the planes roll-pitch,
roll-yaw and pitch-yaw through zero torque; a strategy's section is how far it delivers
exact limit, found by bisection along 72 directions from zero torque
(:func:`flightmix.analysis.analyse` with ``keep_points``).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from flightmix.atomic import write_bytes_atomic
from flightmix.errors import OutputExistsError, one_line
from flightmix.plot import PlotError

_SUFFIXES = (".png", ".svg", ".pdf")
_COLOURS = {"firmware": "tab:red", "px4": "tab:blue", "ardupilot": "tab:green",
            "betaflight": "tab:purple", "optimal": "tab:orange"}  # fmt: skip
_AXES = ("Qx (roll)", "Qy (pitch)", "Qz (yaw)")


def check_output(path: str, *, force: bool) -> None:
    """Refuse a bad ``--plot`` path before any work (directory, suffix, existing file)."""
    out = os.fspath(path)
    if os.path.isdir(out):
        raise PlotError(f"{out}: is a directory; expected a .png, .svg or .pdf file name")
    if os.path.splitext(out)[1].lower() not in _SUFFIXES:
        raise PlotError(f"{out}: expected a .png, .svg or .pdf file name")
    parent = os.path.dirname(out) or "."
    if not os.path.isdir(parent):
        raise PlotError(f"{out}: directory {parent} does not exist")
    if not force and os.path.lexists(out):
        raise OutputExistsError(f"{out}: exists; pass force=True to overwrite")


#: Outlines closer than this fraction of the section's extent (along each axis) are drawn as
#: coinciding: about a line width on the page.
COINCIDE_FRACTION = 0.005
#: A section whose extents differ by more than this ratio is stretched to a readable shape
#: (the yaw torque of a multirotor is often a tenth of its roll torque).
MAX_EQUAL_ASPECT = 3.0
#: Length of one colour's dash where coinciding outlines alternate (points).
_DASH_PT = 5.0


def coinciding_groups(
    outlines: dict[str, Any], extent: tuple[float, float], fraction: float = COINCIDE_FRACTION
) -> list[list[str]]:
    """Strategies whose outlines coincide on the page, in the order given.

    Parameters
    ----------
    outlines
        Strategy name -> (N, 2) outline (the sections sample the same N directions).
    extent
        The section's width and height (torque units): the scale of "coincide".
    fraction
        Largest difference, as a fraction of the extent along each axis.

    Returns
    -------
    list of list of str
        Groups (each non-empty, the first member drawn first); a strategy alone is a group of 1.

    Examples
    --------
    >>> sq = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    >>> coinciding_groups({"a": sq, "b": sq * 1.001, "c": sq * 0.5}, (2.0, 2.0))
    [['a', 'b'], ['c']]
    """
    groups: list[list[str]] = []
    tol = np.array([max(extent[0], 1e-12), max(extent[1], 1e-12)]) * fraction
    for name, pts in outlines.items():
        a = np.asarray(pts, dtype=np.float64)
        for group in groups:
            b = np.asarray(outlines[group[0]], dtype=np.float64)
            if a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol)):
                group.append(name)
                break
        else:
            groups.append([name])
    return groups


def stretch_of(extent: tuple[float, float]) -> float:
    """How much the vertical axis of a section is stretched on the page (1: to scale).

    >>> stretch_of((10.0, 1.0)), stretch_of((2.0, 1.0))
    (10.0, 1.0)
    """
    w, h = extent
    if w <= 0.0 or h <= 0.0:
        return 1.0
    ratio = w / h
    return ratio if ratio > MAX_EQUAL_ASPECT or ratio < 1.0 / MAX_EQUAL_ASPECT else 1.0


def render_attainable(result: Any) -> Any:
    """A matplotlib Figure of ``result`` (an :class:`~flightmix.analysis._allocation.
    AllocationStudy` computed with ``keep_points``).

    Strategies whose section outlines coincide are drawn as one dashed line in their colours
    in turn, so each stays visible, and share one legend entry (``firmware = px4``). A section
    much wider than high (yaw against roll) is stretched to a readable shape and says so.
    """
    from flightmix.plot._draw import new_figure

    physical = result.vehicle.force_units == "N"
    unit = "N m" if physical else "normalised"
    axes = tuple(f"{a}, {unit}" if physical else a for a in _AXES)
    fig = new_figure(12.0, 9.5)
    _draw_attainable_set(fig, result, axes, unit, physical)
    for p, plane in enumerate(((0, 1), (0, 2), (1, 2))):
        _draw_section(fig, result, axes, p, plane)
    fig.suptitle(_suptitle(result, physical), fontsize=10)
    return fig


def _draw_attainable_set(
    fig: Any, result: Any, axes: tuple[str, ...], unit: str, physical: bool
) -> None:
    """The 3-D panel: the attainable set's hull and the points each strategy delivers exactly."""
    from scipy.spatial import ConvexHull

    verts = result.slice_vertices
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    if verts.shape[0] >= 4:
        hull = ConvexHull(verts)
        ax3.plot_trisurf(verts[:, 0], verts[:, 1], verts[:, 2], triangles=hull.simplices,
                         color="0.7", alpha=0.15, linewidth=0.2, edgecolor="0.5")  # fmt: skip
    for name, pts in result.delivered_points.items():
        if pts.shape[0]:
            label = f"{name} {100 * result.fractions[name]:.0f} %"
            colour = _COLOURS.get(name, "k")
            ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1, color=colour, alpha=0.3, label=label)
    ax3.set_xlabel(axes[0], fontsize=8)
    ax3.set_ylabel(axes[1], fontsize=8)
    ax3.set_zlabel(axes[2], fontsize=8)
    volume_unit = "(N m)^3" if physical else "(normalised)"
    ax3.set_title(
        f"attainable torques ({unit}), volume {result.volume:.3g} {volume_unit}", fontsize=10
    )
    ax3.legend(loc="upper left", fontsize=7, markerscale=6, title="delivered exactly",
               title_fontsize=7)  # fmt: skip


def _draw_section(
    fig: Any, result: Any, axes: tuple[str, ...], p: int, plane: tuple[int, int]
) -> None:
    """Panel ``p``: the section through the origin of the torques of axes ``plane``, with the
    attainable region filled and each strategy's outline (coinciding ones as one dashed line)."""
    from matplotlib.legend_handler import HandlerTuple
    from matplotlib.lines import Line2D

    i, j = plane
    ax = fig.add_subplot(2, 2, p + 2)
    k = 3 - i - j
    sections = result.sections
    handles: list[Any] = []
    labels: list[str] = []
    region = sections.get("attainable", [None] * 3)[p]
    if region is not None and len(region):
        area = np.asarray(region, dtype=np.float64)
        extent = (float(np.ptp(area[:, 0])), float(np.ptp(area[:, 1])))
        poly = np.vstack([area, area[:1]])
        handles.append(ax.fill(poly[:, 0], poly[:, 1], color="0.85")[0])
        labels.append("attainable")
    else:
        extent = (0.0, 0.0)
    outlines = {n: sections[n][p] for n in result.fractions if n in sections}
    if extent == (0.0, 0.0) and outlines:
        allpts = np.vstack([np.asarray(v, dtype=np.float64) for v in outlines.values()])
        extent = (float(np.ptp(allpts[:, 0])), float(np.ptp(allpts[:, 1])))
    for group in coinciding_groups(outlines, extent):
        lines = []  # for the legend: each colour solid, side by side
        for m, name in enumerate(group):
            pts = np.asarray(outlines[name], dtype=np.float64)
            poly = np.vstack([pts, pts[:1]])
            style: Any = "-"
            if len(group) > 1:  # the colours in turn along one line
                style = (m * _DASH_PT, (_DASH_PT, (len(group) - 1) * _DASH_PT))
            colour = _COLOURS.get(name, "k")
            ax.plot(poly[:, 0], poly[:, 1], color=colour, lw=2.0, linestyle=style,
                    gid=f"section:{p}:{name}")  # fmt: skip
            lines.append(Line2D([], [], color=colour, lw=2.0))
        handles.append(tuple(lines))
        labels.append(" = ".join(group) + (" (same outline)" if len(group) > 1 else ""))
    ax.set_xlabel(axes[i], fontsize=9)
    stretch = stretch_of(extent)
    if stretch == 1.0:
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_ylabel(axes[j], fontsize=9)
    else:
        ax.set_box_aspect(0.75)
        ax.set_ylabel(f"{axes[j]} (stretched x{stretch:.2g})", fontsize=9)
    ax.set_title(f"section {_AXES[k].split()[0]} = 0", fontsize=10)
    # below the panel, clear of the outlines
    ax.legend(handles, labels, fontsize=7, handler_map={tuple: HandlerTuple(ndivide=None)},
              handlelength=3.0, loc="upper center", bbox_to_anchor=(0.5, -0.16),
              ncol=2, frameon=False)  # fmt: skip


def _suptitle(result: Any, physical: bool) -> str:
    """The figure's title: the vehicle, the collective, failed outputs and the hover verdict."""
    import textwrap

    failed = f", failed outputs {', '.join(map(str, result.failed))}" if result.failed else ""
    name = one_line(result.vehicle.name, 120)
    fz = result.fz + 0.0
    if physical:
        thrust = f"Fz = {fz:.4g} N"
    else:
        thrust = f"Fz = {fz:.4g} (normalised: {result.thrust_fraction():.3g} of full thrust)"
    hover = textwrap.fill(f"hover: {one_line(result.hover.verdict(), 400)}", 150)
    return f"{name}: torque authority at {thrust}{failed}\n{hover}"


def save_attainable_plot(result: Any, path: str, *, force: bool, dpi: float = 100.0) -> None:
    """Render ``result`` and write it to ``path`` atomically."""
    from flightmix.plot._draw import figure_bytes

    check_output(path, force=force)
    fig = render_attainable(result)
    data = figure_bytes(fig, os.path.splitext(path)[1].lower()[1:], dpi)
    write_bytes_atomic(path, data, force=force)
