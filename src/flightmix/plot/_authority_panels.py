"""Matplotlib drawing of an authority set below a top view: one panel per plane of torques
(:func:`draw_authority`), for :func:`flightmix.plot._draw.render_layout`.

Every number comes from :class:`flightmix.analysis.Authority`; matplotlib is imported inside
the functions only. Torques in the authority's units (N m, or normalised).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import AXIS_NAMES, SATURATION_FACTOR, Authority, limit_text

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["draw_authority"]

#: Colours of the set delivered exactly and of what the firmware delivers when saturated.
_EXACT_COLOUR = "#1f77b4"
_SATURATED_COLOUR = "#d62728"


def draw_authority(axes: Sequence[Axes], auth: Authority, *, legend_ax: Axes | None = None) -> None:
    """One panel per plane of ``auth``: the exact reachable set (filled) and what the firmware
    delivers for twice the limit (dashed). Each axis is scaled to its own range (yaw authority is
    often far smaller than roll and pitch), so shapes are not to a common scale.

    The legend goes into ``legend_ax`` (an axes of its own, below the panels, turned off), else
    into the first panel.
    """
    units = auth.torque_units
    if legend_ax is not None:
        legend_ax.set_axis_off()
    for ax, plane in zip(axes, auth.planes, strict=True):
        i, j = plane.axes
        ax.set_xlabel(f"{AXIS_NAMES[i]} ({units})", fontsize=9)
        ax.set_ylabel(f"{AXIS_NAMES[j]} ({units})", fontsize=9)
        ax.set_box_aspect(1.0)
        if not auth.feasible:
            ax.set_xticks([])
            ax.set_yticks([])
            _say_none(ax, "hover thrust is not delivered:\nno authority", i, j)
            continue
        _draw_plane(ax, plane.axes, plane.boundary, plane.saturated)
        if not np.any(plane.limit > 0):
            _say_none(ax, "no torque in this plane\nis delivered exactly", i, j)
        _draw_limits(ax, auth, i, j)
        _set_limits(ax, plane.boundary, plane.saturated)
    if auth.feasible:
        _draw_legend(axes, legend_ax)
    axes[1].set_title(_title(auth), fontsize=10)


def _say_none(ax: Axes, text: str, i: int, j: int) -> None:
    """Why the panel of axes ``i``, ``j`` shows no authority, in its middle."""
    ax.text(
        0.5,
        0.5,
        text,
        ha="center",
        va="center",
        transform=ax.transAxes,
        fontsize=9,
        color=_SATURATED_COLOUR,
        gid=f"authority-none:{i}{j}",
    )


def _closed(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """A polygon's points (k, 2) with the first repeated at the end."""
    return np.vstack([points, points[:1]])


def _draw_plane(
    ax: Axes,
    plane_axes: tuple[int, int],
    boundary: NDArray[np.float64],
    saturated: NDArray[np.float64],
) -> None:
    """The set delivered exactly (filled) and the saturated one (dashed), with the zero lines."""
    i, j = plane_axes
    b, s = _closed(boundary), _closed(saturated)
    ax.fill(
        b[:, 0],
        b[:, 1],
        color=_EXACT_COLOUR,
        alpha=0.3,
        lw=0,
        gid=f"authority:{i}{j}",
        label="delivered exactly",
    )
    ax.plot(b[:, 0], b[:, 1], color=_EXACT_COLOUR, lw=1.5)
    ax.plot(
        s[:, 0],
        s[:, 1],
        "--",
        color=_SATURATED_COLOUR,
        lw=1.2,
        gid=f"saturated:{i}{j}",
        label=f"delivered when asking {SATURATION_FACTOR:g}x the limit",
    )
    ax.axhline(0.0, color="#999999", lw=0.6)
    ax.axvline(0.0, color="#999999", lw=0.6)
    ax.tick_params(labelsize=8)


def _draw_limits(ax: Axes, auth: Authority, i: int, j: int) -> None:
    """The authority about axes ``i`` and ``j`` as text, top left of the panel."""
    units = auth.torque_units
    shown = [limit_text(auth.axis_limits[a, 0], auth.axis_limits[a, 1]) for a in (i, j)]
    unit = "" if units == "normalised" else f" {units}"
    lines = [
        f"{AXIS_NAMES[a].split()[0]}: {text}{unit if text != 'none' else ''}"
        for a, text in zip((i, j), shown, strict=True)
    ]
    ax.text(
        0.02,
        0.98,
        "\n".join(lines),
        transform=ax.transAxes,
        va="top",
        ha="left",
        fontsize=7.5,
        bbox={"facecolor": "white", "alpha": 0.8, "lw": 0},
    )


def _set_limits(ax: Axes, boundary: NDArray[np.float64], saturated: NDArray[np.float64]) -> None:
    """Each axis of the panel scaled to its own range (both sets, 15 % margin)."""
    both = np.abs(np.vstack([_closed(boundary), _closed(saturated)]))
    for set_lim, extent in ((ax.set_xlim, both[:, 0].max()), (ax.set_ylim, both[:, 1].max())):
        half = 1.15 * float(extent) if extent > 0 else 1.0
        set_lim(-half, half)


def _draw_legend(axes: Sequence[Axes], legend_ax: Axes | None) -> None:
    """The legend of the panels: into ``legend_ax``, else into the first panel."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [
        Patch(
            facecolor=_EXACT_COLOUR, alpha=0.3, edgecolor=_EXACT_COLOUR, label="delivered exactly"
        ),
        Line2D(
            [],
            [],
            color=_SATURATED_COLOUR,
            lw=1.2,
            linestyle="--",
            label=f"delivered when asking {SATURATION_FACTOR:g}x the limit",
        ),
    ]
    if legend_ax is not None:
        legend_ax.legend(handles=handles, loc="center", fontsize=8, ncol=2, frameon=False)
    else:
        axes[0].legend(handles=handles, loc="lower left", fontsize=7)


def _title(auth: Authority) -> str:
    """The panels' title: where the authority is taken, and from which torque it counts."""
    when = "hover" if auth.throttle_axis == 2 else "cruise throttle"
    title = f"torque authority at {when} ({auth.hover_note}), firmware saturation included"
    offset = auth.hover_torque_offset
    if offset is not None:
        unit = "" if auth.torque_units == "normalised" else f" {auth.torque_units}"
        q = ", ".join(f"{x:+.3g}" for x in offset)
        title += f"\ncounted from the torque hover already makes, Q = ({q}){unit}"
    return title
