"""The drawings, checked through the figure objects: rotors, labels, spin arrows, surfaces."""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from flightmix.firmware._canned import CANNED_NAMES, LAYOUTS, canned_id
from flightmix.model._airframe import Airframe, Rotor
from flightmix.plot import PlotError
from flightmix.plot._draw import Drawing, figure_bytes, render, render_layout
from flightmix.plot._geometry import airframe_layout
from flightmix.plot._source import canned_source

EXPECTED_ROTORS = {0: 10, 9: 1, 10: 1, **{i: len(r) for i, r in LAYOUTS.items()}}


def by_gid(drawing: Drawing, prefix: str) -> dict[str, Any]:
    """Artists of the figure whose gid starts with ``prefix``, by gid."""
    found: dict[str, Any] = {}
    for artist in drawing.figure.findobj():
        gid = artist.get_gid()
        if gid and gid.startswith(prefix):
            found[gid] = artist
    return found


def sense(points: np.ndarray, centre: tuple[float, float]) -> str:
    """Turning sense of a polyline around ``centre`` on the page (independent of draw.py)."""
    p = points - np.asarray(centre)
    angles = np.unwrap(np.arctan2(p[:, 1], p[:, 0]))
    return "CCW" if angles[-1] > angles[0] else "CW"


@pytest.fixture(scope="module")
def drawings() -> dict[str, Drawing]:
    return {name: render(canned_source(name)) for name in CANNED_NAMES}


@pytest.mark.parametrize("name", CANNED_NAMES)
def test_every_canned_mixer_draws_its_rotors_and_labels(
    drawings: dict[str, Drawing], name: str
) -> None:
    d = drawings[name]
    n = EXPECTED_ROTORS[canned_id(name)]
    discs = by_gid(d, "rotor:")
    labels = by_gid(d, "label:")
    assert len(d.rotors) == len(discs) == len(labels) == n
    for r in d.rotors:
        assert discs[f"rotor:M{r.number}"] is r.disc
        text = labels[f"label:M{r.number}"].get_text()
        assert text.startswith(f"rotor{d.rotors.index(r)} (out {r.number - 1}")
        assert r.disc.get_center() == pytest.approx(r.glyph.centre)
    # the nose marker is on the centreline, above everything drawn
    nose = by_gid(d, "nose")["nose"]
    assert nose.get_text() == "nose"
    tops = [r.disc.get_center()[1] + r.glyph.diameter_m / 2 for r in d.rotors]
    assert nose.xy[0] == 0.0 and nose.xy[1] > max(tops)


@pytest.mark.parametrize("mixer_id", sorted(LAYOUTS), ids=[CANNED_NAMES[i] for i in LAYOUTS])
def test_spin_arrows_turn_as_the_firmware_layouts(
    drawings: dict[str, Drawing], mixer_id: int
) -> None:
    d = drawings[CANNED_NAMES[mixer_id]]
    arcs = by_gid(d, "spin:")
    heads = by_gid(d, "spin-head:")
    assert len(arcs) == len(heads) == len(LAYOUTS[mixer_id])
    for r, spec in zip(d.rotors, LAYOUTS[mixer_id], strict=True):
        arc = arcs[f"spin:M{r.number}:{spec.spin}"]  # gid names the direction drawn
        pts = np.asarray(arc.get_xydata())
        assert sense(pts, r.disc.get_center()) == spec.spin
        assert r.drawn_spin == spec.spin
        # the arrow head sits on the arc's end and points along it
        head = heads[f"spin-head:M{r.number}"]
        assert head.xy == pytest.approx(tuple(pts[-1]))
        assert any(np.allclose(head.xyann, p) for p in pts[:-1])
        # the arc stays on the disc
        radius = np.linalg.norm(pts - np.asarray(r.disc.get_center()), axis=1)
        assert (radius < r.glyph.diameter_m / 2).all()


def test_legend_names_the_spins(drawings: dict[str, Drawing]) -> None:
    texts = [t.get_text() for t in drawings["quad_x"].legend.get_texts()]
    assert texts == ["CCW seen from above", "CW seen from above"]
    y6 = [t.get_text() for t in drawings["y6"].legend.get_texts()]
    assert any(t.startswith("coaxial pair") for t in y6)
    esc = [t.get_text() for t in drawings["esc_calibration"].legend.get_texts()]
    assert esc == ["spin not set by the mixer"]


def test_coaxial_discs_side_by_side(drawings: dict[str, Drawing]) -> None:
    d = drawings["x8"]
    centres = {tuple(np.round(r.disc.get_center(), 9)) for r in d.rotors}
    assert len(centres) == 8  # no disc hidden under its partner
    for upper, lower in zip(d.rotors[0::2], d.rotors[1::2], strict=True):
        assert upper.glyph.true_centre == pytest.approx(lower.glyph.true_centre)
        gap = np.subtract(upper.disc.get_center(), lower.disc.get_center())
        assert np.linalg.norm(gap) == pytest.approx(upper.glyph.diameter_m)
        assert upper.label_text.endswith(", upper)") and lower.label_text.endswith(", lower)")


def test_fixed_wing_surfaces_drawn(drawings: dict[str, Drawing]) -> None:
    d = drawings["fixedwing"]
    patches = [a for g, a in by_gid(d, "surface:").items()]
    assert {p.get_gid() for p in patches} == {"surface:out0", "surface:out1", "surface:out2"}
    assert len(d.surfaces) == 3 and len(d.surfaces[0].patches) == 2  # both ailerons
    labels = {g: a.get_text() for g, a in by_gid(d, "surface-label:").items()}
    assert labels["surface-label:out0"].startswith("aileron (out 0)")
    assert labels["surface-label:out1"].startswith("elevator (out 1)")
    assert labels["surface-label:out2"].startswith("rudder (out 2)")
    (motor,) = d.rotors
    assert motor.arc is None and motor.label_text == "rotor0 (out 4, throttle)"
    tilt = by_gid(d, "tilt:")["tilt:M5"]
    assert tilt.xy[1] > tilt.xyann[1] and tilt.xy[0] == pytest.approx(tilt.xyann[0])  # forward
    vt = {g: a.get_text() for g, a in by_gid(drawings["vtail"], "surface-label:").items()}
    assert vt["surface-label:out1"] == "ruddervator left (out 1)\nout1 = -0.5 Qy + 0.5 Qz"


def test_tilted_axes_and_inverted_rotor() -> None:
    t = math.radians(25)
    rotors = (
        Rotor((0.3, 0.0, 0.0), (0.0, math.sin(t), -math.cos(t)), "CCW", 0),  # tilted right
        Rotor((-0.3, 0.0, 0.0), (0.0, 0.0, 1.0), "CCW", 1),  # thrust down: CW from above
    )
    d = render_layout(airframe_layout(Airframe("tilt", rotors)))
    tilts = by_gid(d, "tilt:")
    assert set(tilts) == {"tilt:M1"}
    arrow = np.subtract(tilts["tilt:M1"].xy, tilts["tilt:M1"].xyann)
    assert arrow[0] > 0 and arrow[1] == pytest.approx(0.0, abs=1e-12)  # to the right (body +y)
    tilted, inverted = d.rotors
    assert tilted.disc.width < tilted.disc.height  # the disc seen at an angle
    assert tilted.disc.width == pytest.approx(tilted.glyph.diameter_m * math.cos(t))
    assert tilted.drawn_spin == "CCW"
    assert inverted.drawn_spin == "CW" and "spin:M2:CW" in by_gid(d, "spin:")


def test_authority_panels() -> None:
    src = canned_source("quad_x")
    d = render(src, with_authority=True, directions=24)
    assert d.authority is not None and len(d.authority_axes) == 3
    fills = by_gid(d, "authority:")
    assert set(fills) == {"authority:01", "authority:02", "authority:12"}
    for plane in d.authority.planes:
        i, j = plane.axes
        xy = np.asarray(fills[f"authority:{i}{j}"].get_xy())
        assert xy[: len(plane.boundary)] == pytest.approx(plane.boundary)
    labels = [ax.get_xlabel() for ax in d.authority_axes]
    assert labels == ["roll Qx (normalised)", "roll Qx (normalised)", "pitch Qy (normalised)"]
    assert len(by_gid(d, "saturated:")) == 3


def test_picture_formats_and_no_pyplot(drawings: dict[str, Drawing]) -> None:
    fig = drawings["hex_x"].figure
    assert figure_bytes(fig, "png").startswith(b"\x89PNG\r\n\x1a\n")
    assert b"<svg" in figure_bytes(fig, "svg")[:1000]
    assert figure_bytes(fig, "pdf").startswith(b"%PDF")
    with pytest.raises(PlotError):
        figure_bytes(fig, "gif")
    assert "matplotlib.pyplot" not in sys.modules


def display_sense(drawn: Any, ax: Any) -> str:
    """Turning sense of a rotor's spin arc as it appears in the rendered picture (display
    coordinates, y up): catches an inverted axis as well as a wrong arc."""
    pts = ax.transData.transform(np.asarray(drawn.arc.get_xydata()))
    centre = ax.transData.transform(np.asarray(drawn.disc.get_center()))
    return sense(pts, tuple(centre))


@pytest.mark.parametrize("mixer_id", sorted(LAYOUTS), ids=[CANNED_NAMES[i] for i in LAYOUTS])
def test_spin_arrows_in_the_picture_and_nose_up(
    drawings: dict[str, Drawing], mixer_id: int
) -> None:
    d = drawings[CANNED_NAMES[mixer_id]]
    assert not d.top.xaxis_inverted() and not d.top.yaxis_inverted()
    for r, spec in zip(d.rotors, LAYOUTS[mixer_id], strict=True):
        assert display_sense(r, d.top) == spec.spin
    # nose up in the picture: motor 1 of quad X is up and right of the centre
    if CANNED_NAMES[mixer_id] == "quad_x":
        m1 = d.top.transData.transform(d.rotors[0].disc.get_center())
        c = d.top.transData.transform((0.0, 0.0))
        assert m1[0] > c[0] and m1[1] > c[1]


@pytest.mark.parametrize("name", ["quad_x", "hex_tilted", "y6", "x8"])
def test_designed_params_spin_arrows_match_the_airframe(name: str) -> None:
    from flightmix.design import design_mixer
    from flightmix.formats._flightmix_file import load_airframe
    from flightmix.plot._source import params_source

    path = Path(__file__).resolve().parents[2] / "examples" / "airframes" / f"{name}.yaml"
    af = load_airframe(path)
    d = render(params_source(design_mixer(af).params, name=f"{name}.yaml"))
    assert len(d.rotors) == len(by_gid(d, "rotor:")) == len(af.rotors)
    for k, (drawn, rotor) in enumerate(zip(d.rotors, af.rotors, strict=True)):
        assert drawn.number == rotor.output + 1
        assert drawn.label_text.startswith(f"rotor{k} (out {rotor.output}")
        assert drawn.drawn_spin == rotor.spin  # every example rotor thrusts upwards
        assert display_sense(drawn, d.top) == rotor.spin
        assert f"spin:M{drawn.number}:{rotor.spin}" in by_gid(d, "spin:")
        # the disc is drawn where the airframe has the rotor (coaxial pairs side by side)
        hub = drawn.glyph.true_centre
        assert hub == pytest.approx((rotor.position_m[1], rotor.position_m[0]), abs=1e-4)
    if name in ("y6", "x8"):
        texts = [t.get_text() for t in d.legend.get_texts()]
        assert "coaxial pair, drawn side by side (which is upper: not known)" in texts


def test_authority_legend_is_clear_of_the_panels() -> None:
    d = render(canned_source("quad_x"), with_authority=True, directions=8)
    assert all(ax.get_legend() is None for ax in d.authority_axes)
    legends = [ax.get_legend() for ax in d.figure.axes if ax.get_legend() is not None]
    texts = [[t.get_text() for t in leg.get_texts()] for leg in legends]
    assert ["delivered exactly", "delivered when asking 2x the limit"] in texts


def test_no_authority_is_said_not_drawn_as_minus_zero() -> None:
    d = render(canned_source("esc_calibration"), with_authority=True, directions=8)
    assert set(by_gid(d, "authority-none:")) == {
        "authority-none:01",
        "authority-none:02",
        "authority-none:12",
    }
    texts = [t.get_text() for ax in d.authority_axes for t in ax.texts]
    assert any("roll: none" in t and "yaw: none" in t for t in texts)
    assert not any("-0" in t for t in texts)
