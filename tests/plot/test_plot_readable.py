"""Pictures read at a glance (issue 20, item 8): no label cut or overlapping another, titles
with units, coinciding strategy outlines each visible and named, sections of readable shape.

Measured with matplotlib's Agg renderer: the window extent of every text drawn."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from flightmix.analysis._allocation import analyse, collective_for, vehicle_of_source
from flightmix.design import design_mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.plot._authority_set import (
    coinciding_groups,
    render_attainable,
    stretch_of,
)
from flightmix.plot._draw import render
from flightmix.plot._sim_trace import event_tags, trace_figure
from flightmix.plot._source import load_source, params_source

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
STRATEGIES = ("firmware", "px4", "ardupilot", "betaflight", "optimal")


def _texts(fig: Any) -> list[Any]:
    """Every visible, non-empty text of ``fig`` (titles, labels, annotations, legends)."""
    from matplotlib.text import Text

    fig.draw_without_rendering()
    ticks = set()  # tick labels: matplotlib keeps some outside the view, never drawn
    for ax in fig.axes:
        for axis in ax._axis_map.values():
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks |= {id(tick.label1), id(tick.label2)}
    return [
        t
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and id(t) not in ticks
    ]


def _extent(t: Any) -> Any:
    return t.get_window_extent(renderer=t.figure.canvas.get_renderer())


def _assert_inside(fig: Any, texts: Iterable[Any]) -> None:
    box = fig.bbox
    for t in texts:
        e = _extent(t)
        where = repr(t.get_text()[:60])
        assert e.x0 >= box.x0 - 0.5 and e.x1 <= box.x1 + 0.5, f"{where} cut at the side"
        assert e.y0 >= box.y0 - 0.5 and e.y1 <= box.y1 + 0.5, f"{where} cut at top or bottom"


def _assert_apart(texts: list[Any]) -> None:
    for i, a in enumerate(texts):
        for b in texts[i + 1 :]:
            ea, eb = _extent(a), _extent(b)
            overlap = min(ea.x1, eb.x1) - max(ea.x0, eb.x0), min(ea.y1, eb.y1) - max(ea.y0, eb.y0)
            assert min(overlap) <= 0.5, f"{a.get_text()!r} overlaps {b.get_text()!r}"


# -- flightmix plot -----------------------------------------------------------------------------
def _top_view_texts(drawing: Any) -> list[Any]:
    """The rotor labels and the tilt labels drawn on the top view."""
    seen = {id(t): t for t in drawing.top.texts + [r.label for r in drawing.rotors]}
    return [
        t
        for t in seen.values()
        if t.get_visible() and t.get_text().strip() and t.get_gid() != "notes"
    ]


@pytest.mark.parametrize("name", ["hex_tilted", "x8", "quadplane", "y6", "vtail"])
def test_airframe_pictures_keep_every_label_whole_and_apart(name: str) -> None:
    drawing = render(load_source(str(AIRFRAMES / f"{name}.yaml")))
    _assert_inside(drawing.figure, _texts(drawing.figure))
    _assert_apart(_top_view_texts(drawing))


def test_hex_tilted_tilt_angles_are_in_the_rotor_labels() -> None:
    """They were drawn at the arrow tips, where two neighbours' tips meet ("10°10°")."""
    drawing = render(load_source(str(AIRFRAMES / "hex_tilted.yaml")))
    labels = [r.label_text for r in drawing.rotors]
    assert labels == [f"rotor{i} (out {i}), tilted 10°" for i in range(6)]
    labels_drawn = {id(r.label) for r in drawing.rotors}
    assert not [t for t in drawing.top.texts if "°" in t.get_text() and id(t) not in labels_drawn]


def test_parameter_file_subtitle_is_wrapped_not_cut() -> None:
    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    drawing = render(params_source(design_mixer(af).params, name="hex_x.params"))
    title = drawing.top.get_title()
    assert "PROP_DIAMETER" in title and len(title.splitlines()) >= 3  # wrapped
    _assert_inside(drawing.figure, _texts(drawing.figure))


def test_the_checker_of_these_tests_sees_a_cut_label() -> None:
    """The measurement can fail: a title as long as the old subtitle, unwrapped, is cut."""
    drawing = render(load_source("quad_x"))
    drawing.top.set_title("to scale (m): rotors inferred from the physical mixer matrix " * 3)
    with pytest.raises(AssertionError, match="cut at the side"):
        _assert_inside(drawing.figure, _texts(drawing.figure))


# -- flightmix authority --plot -----------------------------------------------------------------
@pytest.fixture(scope="module")
def hex_authority() -> Any:
    source = load_source(str(AIRFRAMES / "hex_x.yaml"))
    vehicle = vehicle_of_source(source)
    fz = collective_for(vehicle, thrust_fraction=None, thrust_n=None, mass_kg=None)
    assert source.mixer is not None
    result = analyse(vehicle, source.mixer, fz, failed=[], strategies=STRATEGIES, keep_points=300)
    return result, render_attainable(result)


def test_authority_title_and_axes_carry_units(hex_authority: Any) -> None:
    result, fig = hex_authority
    title = fig.get_suptitle()
    assert f"Fz = {result.fz:.4g} N" in title and "Fz = -25.5 N" in title
    panels = [ax for ax in fig.axes if ax.name != "3d"]
    assert len(panels) == 3
    for ax in panels:
        assert ax.get_xlabel().endswith("N m") and "N m" in ax.get_ylabel()
    _assert_inside(fig, _texts(fig))


def _colour_pixels(fig: Any, ax: Any, colour: str) -> int:
    """How many pixels of ``ax`` are (nearly) ``colour`` in the rendered picture."""
    from matplotlib.colors import to_rgb

    fig.canvas.draw()
    image = np.asarray(fig.canvas.buffer_rgba())[:, :, :3].astype(float) / 255.0
    box = ax.get_window_extent()
    height = image.shape[0]
    crop = image[int(height - box.y1) : int(height - box.y0), int(box.x0) : int(box.x1)]
    return int((np.abs(crop - np.array(to_rgb(colour))).max(axis=2) < 0.08).sum())


def test_coinciding_outlines_each_visible_and_named(hex_authority: Any) -> None:
    """On a hex X the firmware, PX4, ArduPilot and Betaflight sections agree to 1e-3 N m: each
    colour must still show (drawn on top of each other, only Betaflight's purple did)."""
    _, fig = hex_authority
    panels = [ax for ax in fig.axes if ax.name != "3d"]
    colours = {"firmware": "tab:red", "px4": "tab:blue", "ardupilot": "tab:green",
               "betaflight": "tab:purple", "optimal": "tab:orange"}  # fmt: skip
    for ax in panels:
        for name, colour in colours.items():
            assert _colour_pixels(fig, ax, colour) > 150, (ax.get_title(), name)
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend == [
            "attainable",
            "firmware = px4 = ardupilot = betaflight (same outline)",
            "optimal",
        ]


def test_the_pixel_count_sees_a_hidden_outline(hex_authority: Any) -> None:
    """The measurement can fail: the same outlines drawn solid, one over the other, hide all
    colours but the last."""
    result, _ = hex_authority
    from flightmix.plot._draw import new_figure

    fig = new_figure(6.0, 5.0)
    ax = fig.add_subplot(1, 1, 1)
    for name, colour in (("firmware", "tab:red"), ("betaflight", "tab:purple")):
        pts = np.vstack([result.sections[name][0], result.sections[name][0][:1]])
        ax.plot(pts[:, 0], pts[:, 1], color=colour, lw=2.0)
    assert _colour_pixels(fig, ax, "tab:red") < 20 < _colour_pixels(fig, ax, "tab:purple")


def test_yaw_sections_are_not_slivers(hex_authority: Any) -> None:
    """Yaw authority is a tenth of roll's: drawn to scale, the sections were slivers."""
    _, fig = hex_authority
    fig.canvas.draw()  # laid out as saved (alone, or first on a worker, it was never drawn)
    panels = [ax for ax in fig.axes if ax.name != "3d"]
    shapes = []
    for ax in panels:
        box = ax.get_window_extent(renderer=fig.canvas.get_renderer())
        y0, y1 = ax.get_ylim()
        x0, x1 = ax.get_xlim()
        # the drawn attainable region's height over its width, on the page
        region = ax.patches[0].get_path().vertices
        h = np.ptp(region[:, 1]) / (y1 - y0) * box.height
        w = np.ptp(region[:, 0]) / (x1 - x0) * box.width
        shapes.append(h / w)
    assert shapes[0] == pytest.approx(5.615 / 4.862, rel=0.05)  # roll-pitch: to scale
    assert min(shapes) > 0.4, shapes
    assert "stretched" in panels[1].get_ylabel() and "stretched" in panels[2].get_ylabel()


def test_coinciding_groups_and_stretch() -> None:
    """Outlines within 0.5 % of the extent (here 0.01) coincide; 1 % apart they do not."""
    sq = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    groups = coinciding_groups({"a": sq, "b": sq + 0.02, "c": sq + 0.009}, (2.0, 2.0))
    assert groups == [["a", "c"], ["b"]]
    assert coinciding_groups({"a": sq, "b": sq[::-1]}, (2.0, 2.0)) == [["a"], ["b"]]
    assert stretch_of((10.0, 1.0)) == 10.0 and stretch_of((1.0, 2.5)) == 1.0


def test_quad_x_all_five_coincide_in_every_section() -> None:
    source = load_source("quad_x")
    vehicle = vehicle_of_source(source)
    fz = collective_for(vehicle, thrust_fraction=None, thrust_n=None, mass_kg=None)
    assert source.mixer is not None
    result = analyse(vehicle, source.mixer, fz, failed=[], strategies=STRATEGIES, keep_points=100)
    fig = render_attainable(result)
    assert "Fz = -0.5 (normalised: 0.5 of full thrust)" in fig.get_suptitle()
    for ax in [ax for ax in fig.axes if ax.name != "3d"]:
        legend = [t.get_text() for t in ax.get_legend().get_texts()]
        assert legend == ["attainable", " = ".join(STRATEGIES) + " (same outline)"]


# -- flightmix sim --plot -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def failure_flight() -> Any:
    from flightmix.sim._loop import simulate
    from flightmix.sim._scenario import builtin_scenario

    af = load_airframe(AIRFRAMES / "hex_x.yaml")
    scenario = dataclasses.replace(builtin_scenario("motor-failure"), duration_s=3.2)
    return simulate(design_mixer(af).params, af, scenario)


def test_sim_event_labels_whole_and_tags_apart(failure_flight: Any) -> None:
    events = ((0.05, "arm"), (0.07, "output 0 thrust x0.0 " * 4), (0.09, "gust"), (3.0, "step"))
    result = dataclasses.replace(failure_flight, events=events)
    fig = trace_figure(result)
    texts = _texts(fig)
    _assert_inside(fig, texts)
    tags = [t for t in texts if (t.get_gid() or "").startswith("event:")]
    assert [t.get_text() for t in tags] == ["1", "2", "3", "4"]
    _assert_apart(tags)
    listed = fig.axes[0].get_title(loc="left")
    assert "1 arm (t = 0.05 s)" in listed and "4 step (t = 3.00 s)" in listed


def test_sim_title_says_the_crash_time_once(failure_flight: Any) -> None:
    result = dataclasses.replace(
        failure_flight, verdict="crashed", reason="tilted past 90 degrees at t = 3.100 s",
        crash_t_s=3.1,
    )  # fmt: skip
    title = trace_figure(result).get_suptitle()
    assert title.count("t = ") == 1
    bare = dataclasses.replace(result, reason="tilted past 90 degrees")
    assert trace_figure(bare).get_suptitle().endswith("(tilted past 90 degrees at t = 3.10 s)")


def test_event_tags_rows() -> None:
    assert event_tags([0.0, 0.01, 0.02, 5.0], 10.0) == [0, 1, 2, 0]
    assert event_tags([0.0, 1.0, 2.0], 10.0) == [0, 0, 0]
