"""Drawing of ``flightmix authority --plot``: the attainable torque set at one thrust, in 3-D and
in its three axis planes, with the part each strategy delivers exactly.

The attainable set is exact (its vertices, from :mod:`flightmix.analysis.attainable`); a
strategy's part is the convex hull of the sampled torques it delivered exactly (its true region
is drawn convex: PX4's may have dents a hull fills). The sections are the planes roll-pitch,
roll-yaw and pitch-yaw through zero torque; a strategy's section is how far it delivers
exact limit, found by bisection along 72 directions from zero torque
(:func:`flightmix.analysis.allocation.analyse` with ``keep_points``).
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


def render_attainable(result: Any) -> Any:
    """A matplotlib Figure of ``result`` (an :class:`~flightmix.analysis.allocation.
    AuthorityResult` computed with ``keep_points``)."""
    from scipy.spatial import ConvexHull

    from flightmix.plot.draw import new_figure

    fig = new_figure(12.0, 9.0)
    verts = result.slice_vertices
    ax3 = fig.add_subplot(2, 2, 1, projection="3d")
    units = "N m" if result.vehicle.units == "N" else "normalised"
    if verts.shape[0] >= 4:
        hull = ConvexHull(verts)
        ax3.plot_trisurf(verts[:, 0], verts[:, 1], verts[:, 2], triangles=hull.simplices,
                         color="0.7", alpha=0.15, linewidth=0.2, edgecolor="0.5")  # fmt: skip
    for name, pts in result.delivered_points.items():
        if pts.shape[0]:
            label = f"{name} {100 * result.fractions[name]:.0f} %"
            colour = _COLOURS.get(name, "k")
            ax3.scatter(pts[:, 0], pts[:, 1], pts[:, 2], s=1, color=colour, alpha=0.3, label=label)
    ax3.set_xlabel(_AXES[0])
    ax3.set_ylabel(_AXES[1])
    ax3.set_zlabel(_AXES[2])
    ax3.set_title(f"attainable torques ({units}), volume {result.volume:.3g}")
    ax3.legend(loc="upper left", fontsize=7, markerscale=6)
    for p, (i, j) in enumerate(((0, 1), (0, 2), (1, 2))):
        ax = fig.add_subplot(2, 2, p + 2)
        k = 3 - i - j
        sections = result.sections
        if "attainable" in sections:
            poly = np.vstack([sections["attainable"][p], sections["attainable"][p][:1]])
            ax.fill(poly[:, 0], poly[:, 1], color="0.85", label="attainable")
        for name in result.fractions:
            if name in sections:
                poly = np.vstack([sections[name][p], sections[name][p][:1]])
                ax.plot(poly[:, 0], poly[:, 1], color=_COLOURS.get(name, "k"), label=name)
        ax.set_xlabel(_AXES[i])
        ax.set_ylabel(_AXES[j])
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_title(f"section {_AXES[k].split()[0]} = 0")
        ax.legend(fontsize=7)
    failed = f", failed outputs {', '.join(map(str, result.failed))}" if result.failed else ""
    name = one_line(result.vehicle.name, 120)
    fig.suptitle(f"{name}: torque authority at Fz = {result.fz:.4g}{failed}\n"
                 f"hover: {result.hover.verdict()[:90]}", fontsize=10)  # fmt: skip
    return fig


def save_attainable_plot(result: Any, path: str, *, force: bool, dpi: float = 100.0) -> None:
    """Render ``result`` and write it to ``path`` atomically."""
    from flightmix.plot.draw import figure_bytes

    check_output(path, force=force)
    fig = render_attainable(result)
    data = figure_bytes(fig, os.path.splitext(path)[1].lower()[1:], dpi)
    write_bytes_atomic(path, data, force=force)
