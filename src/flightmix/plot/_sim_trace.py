"""Pictures of a simulated flight (``flightmix sim --plot FILE``): matplotlib only here.

Four panels sharing the time axis: attitude with its set-points, body rates, motor outputs with
saturated stretches shaded, and altitude; the scenario's events (faults, steps, arming) are
dotted vertical lines with a number, written out above the attitude panel; a crash is a red
line.
"""

from __future__ import annotations

import io
import os
import textwrap
from collections.abc import Sequence
from typing import Any

import numpy as np

from flightmix.atomic import write_bytes_atomic
from flightmix.errors import one_line
from flightmix.plot import PlotError
from flightmix.sim import SimResult

_FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: Events not drawn (mode changes the controller makes every flight).
_QUIET_EVENTS = ("rc", "offboard", "altitude")
#: Events closer than this fraction of the time span share a row of number tags no more.
_TAG_GAP = 0.025


def event_tags(times: Sequence[float], span: float) -> list[int]:
    """The row (0 at the top) of each event's number tag: an event within ``_TAG_GAP`` of the
    span of one already in a row goes one row down, so no two tags overlap.

    >>> event_tags([0.0, 0.01, 0.02, 5.0], 10.0)
    [0, 1, 2, 0]
    """
    rows: list[int] = []
    placed: list[tuple[float, int]] = []
    for t_e in times:
        taken = {row for t_o, row in placed if abs(t_o - t_e) < _TAG_GAP * max(span, 1e-9)}
        row = next(r for r in range(len(placed) + 1) if r not in taken)
        rows.append(row)
        placed.append((t_e, row))
    return rows


def trace_figure(result: SimResult) -> Any:
    """A matplotlib Figure of ``result`` (see the module docstring)."""
    from flightmix.plot._draw import new_figure

    t = result.t_s
    fig = new_figure(10.0, 11.0)  # on an Agg canvas: measurable, like every other picture
    axes = fig.subplots(4, 1, sharex=True)
    ax_att, ax_rate, ax_mot, ax_alt = axes
    eul = np.degrees(result.euler_rad)
    sp = np.degrees(result.setpoint)
    for j, (name, colour) in enumerate((("roll", "C0"), ("pitch", "C1"), ("yaw", "C2"))):
        ax_att.plot(t, eul[:, j], color=colour, label=name)
        if j < 2 and np.isfinite(sp[:, j]).any():
            ax_att.plot(t, sp[:, j], color=colour, ls="--", lw=1, label=f"{name} set-point")
    ax_att.set_ylabel("attitude (deg)")
    rates = np.degrees(result.rates_rad_s)
    for j, name in enumerate(("p (roll)", "q (pitch)", "r (yaw)")):
        ax_rate.plot(t, rates[:, j], color=f"C{j}", label=name)
    if np.isfinite(sp[:, 2]).any():
        ax_rate.plot(t, sp[:, 2], color="C2", ls="--", lw=1, label="yaw-rate set-point")
    ax_rate.set_ylabel("body rate (deg/s)")
    motors = result.raw[:, list(result.motor_outputs)] if result.motor_outputs else None
    if motors is not None and motors.size:
        for j, label in enumerate(result.rotor_labels):
            ax_mot.plot(t, motors[:, j], lw=1, label=f"{label} (out {result.motor_outputs[j]})")
        floor = result.motor_floor
        sat = result.armed & ((motors >= 1.0 - 1e-6) | (motors <= floor + 1e-6)).any(axis=1)
        if sat.any():
            ax_mot.fill_between(
                t, 0, 1, where=sat, color="red", alpha=0.12, step="post", label="a motor saturated"
            )
    ax_mot.set_ylim(-0.05, 1.05)
    ax_mot.set_ylabel("motor output (0..1)")
    ax_alt.plot(t, -result.position_m[:, 2], color="k", label="altitude")
    ax_alt.set_ylabel("altitude (m)")
    ax_alt.set_xlabel("time (s)")
    shown = [(t_e, label) for t_e, label in result.events if label not in _QUIET_EVENTS]
    span = float(t[-1] - t[0]) if len(t) > 1 else 1.0
    tags = event_tags([t_e for t_e, _ in shown], span)
    for n, ((t_e, _), row) in enumerate(zip(shown, tags, strict=True), start=1):
        for ax in axes:
            ax.axvline(t_e, color="0.4", ls=":", lw=1)
        # a short number on the line (inside the panel, rows apart where events are close);
        # what happened is written out in the panel's title, which the layout never cuts
        ax_att.annotate(
            str(n), (t_e, 1.0), xycoords=("data", "axes fraction"),
            xytext=(0.0, -3.0 - 12.0 * row), textcoords="offset points",
            ha="center", va="top", fontsize=8, color="0.2",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "0.6", "lw": 0.6},
            gid=f"event:{n}",
        )  # fmt: skip
    if shown:
        listed = "; ".join(
            f"{n} {one_line(label, 80)} (t = {t_e:.2f} s)"
            for n, (t_e, label) in enumerate(shown, start=1)
        )
        ax_att.set_title(
            textwrap.fill(f"events: {listed}", 130), fontsize=8, loc="left", color="0.25"
        )
    if result.crash_t_s is not None:
        for ax in axes:
            ax.axvline(result.crash_t_s, color="red", lw=1.5)
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8, ncol=3)
    title = f"{one_line(result.scenario, 80)}: {result.verdict}"
    if result.reason:
        reason = one_line(result.reason, 200)
        if result.crash_t_s is not None and "t = " not in reason:
            reason += f" at t = {result.crash_t_s:.2f} s"
        title += f" ({reason})"
    fig.suptitle(title)
    return fig


def save_trace_plot(
    result: SimResult, path: str | os.PathLike[str], *, force: bool = False, dpi: float = 100.0
) -> None:
    """Draw ``result`` to ``path`` (.png, .svg or .pdf), atomically, never overwriting a file
    unless ``force``.

    Raises
    ------
    PlotError
        An unknown extension.
    """
    ext = os.path.splitext(os.fspath(path))[1].lower()
    if ext not in _FORMATS:
        raise PlotError(f"{os.fspath(path)}: expected a .png, .svg or .pdf file name")
    fig = trace_figure(result)
    buf = io.BytesIO()
    fig.savefig(buf, format=_FORMATS[ext], dpi=dpi)
    write_bytes_atomic(path, buf.getvalue(), force=force)
