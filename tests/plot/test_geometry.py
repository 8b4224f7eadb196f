"""Layout geometry (no matplotlib): canned layouts, layouts inferred from matrices, airframes."""

from __future__ import annotations

import doctest
import importlib
import math
from pathlib import Path

import numpy as np
import pytest

from flightmix import Mixer, canned_mixer
from flightmix.firmware._canned import CANNED_NAMES, LAYOUTS
from flightmix.model._airframe import Airframe, Rotor, Surface, effectiveness
from flightmix.params._paramset import ParamSet
from flightmix.plot import PlotError
from flightmix.plot._geometry import (
    NOMINAL_ARM_M,
    RotorGlyph,
    airframe_layout,
    canned_layout,
    classify_surface,
    infer_rotors,
    params_layout,
    table_layout,
    to_page,
)

MULTIROTOR_IDS = sorted(LAYOUTS)
ROOT = Path(__file__).resolve().parents[2]


def custom_params(matrix_by_output: dict[int, list[float]], **extra: object) -> ParamSet:
    """A custom mixer (id 11): output b gets the six gains ``matrix_by_output[b]`` (Fx..Qz)."""
    values: dict[str, object] = {"PRIMARY_MIXER": 11, **extra}
    for b, gains in matrix_by_output.items():
        values[f"PRI_MIXER_OUT_{b}"] = values.get(f"PRI_MIXER_OUT_{b}", 2)
        values[f"PRI_MIXER_PWM_{b}"] = 490
        for a, g in enumerate(gains):
            values[f"PRI_MIXER_{a}_{b}"] = float(g)
    return ParamSet.from_mapping(values)


def canned_as_custom(mixer_id: int) -> ParamSet:
    """The applied matrix of a canned mixer stored as a custom mixer."""
    t = canned_mixer(mixer_id)
    motors = [i for i, o in enumerate(t.output_types) if o.label == "motor"]
    return custom_params({b: [float(t.matrix[a, b]) for a in range(6)] for b in motors})


@pytest.mark.parametrize("mixer_id", MULTIROTOR_IDS, ids=[CANNED_NAMES[i] for i in MULTIROTOR_IDS])
def test_canned_layout_follows_the_firmware_layouts(mixer_id: int) -> None:
    layout = canned_layout(mixer_id)
    ring = LAYOUTS[mixer_id]
    assert len(layout.rotors) == len(ring)
    for k, (glyph, spec) in enumerate(zip(layout.rotors, ring, strict=True)):
        assert glyph.output == spec.output
        assert glyph.number == spec.output + 1
        # named as everywhere: rotor{index in the layout} and its board output
        assert glyph.label.startswith(f"rotor{k} (out {spec.output}")
        assert glyph.spin == spec.spin
        # clockwise from the nose: page x = arm sin(angle), page y = arm cos(angle)
        a = math.radians(spec.angle_deg)
        assert glyph.true_centre == pytest.approx(
            (NOMINAL_ARM_M * math.sin(a), NOMINAL_ARM_M * math.cos(a)), abs=1e-9
        )
        assert glyph.tilt_deg == pytest.approx(0.0)
        assert glyph.apparent_spin == glyph.spin


def test_quad_x_motor_one_is_front_right() -> None:
    m1 = canned_layout("quad_x").rotors[0]
    x, y = m1.centre
    assert x > 0 and y > 0  # right and forward on the page
    assert to_page(1.0, 0.0) == (0.0, 1.0)  # body forward is page up


@pytest.mark.parametrize("name", ["y6", "x8"])
def test_coaxial_pairs_are_side_by_side(name: str) -> None:
    layout = canned_layout(name)
    pairs: dict[tuple[float, float], list[RotorGlyph]] = {}
    for r in layout.rotors:
        pairs.setdefault((round(r.true_centre[0], 9), round(r.true_centre[1], 9)), []).append(r)
    assert len(pairs) == len(layout.rotors) // 2
    for hub, (upper, lower) in pairs.items():
        assert upper.coaxial == "upper" and lower.coaxial == "lower"
        assert upper.spin == "CCW" and lower.spin == "CW"
        # the discs are one diameter apart, across the arm, centred on the hub
        c0 = np.array(upper.centre)
        c1 = np.array(lower.centre)
        d = upper.diameter_m
        assert np.linalg.norm(c0 - c1) == pytest.approx(d)
        assert (c0 + c1) / 2 == pytest.approx(np.array(hub), abs=1e-9)
        assert float(np.dot(c0 - c1, np.array(hub))) == pytest.approx(0.0, abs=1e-9)
        # upper on the left of the arm, looking out from the centre
        gap = c0 - c1
        assert hub[0] * gap[1] - hub[1] * gap[0] > 0


def test_discs_do_not_overlap_in_nominal_layouts() -> None:
    for mixer_id in MULTIROTOR_IDS:
        rotors = canned_layout(mixer_id).rotors
        for i, a in enumerate(rotors):
            for b in rotors[i + 1 :]:
                gap = math.dist(a.centre, b.centre)
                assert gap >= (a.diameter_m + b.diameter_m) / 2 - 1e-9, (mixer_id, a, b)


@pytest.mark.parametrize("mixer_id", MULTIROTOR_IDS, ids=[CANNED_NAMES[i] for i in MULTIROTOR_IDS])
def test_inferred_layout_recovers_canned_directions_and_spins(mixer_id: int) -> None:
    layout = params_layout(canned_as_custom(mixer_id), name="custom.yaml")
    assert layout.inferred and "directions, not distances" in layout.subtitle
    assert "custom.yaml" in layout.title and "PRIMARY_MIXER = 11" in layout.title
    for glyph, spec in zip(layout.rotors, LAYOUTS[mixer_id], strict=True):
        assert glyph.spin == spec.spin
        a = math.radians(spec.angle_deg)
        hub = np.array(glyph.true_centre)
        assert hub / np.linalg.norm(hub) == pytest.approx(
            np.array([math.sin(a), math.cos(a)]), abs=2e-3
        )
        assert np.linalg.norm(hub) == pytest.approx(NOMINAL_ARM_M, rel=2e-3)
        assert glyph.tilt_deg == pytest.approx(0.0, abs=1e-3)


def test_inferred_coaxial_pair_has_unknown_order() -> None:
    layout = params_layout(canned_as_custom(8))
    assert {r.coaxial for r in layout.rotors} == {"pair"}


def tilted_hex(tilt_deg: float = 20.0) -> Airframe:
    rotors = []
    for i in range(6):
        a = math.radians(30 + 60 * i)
        t = math.radians(tilt_deg) * (1 if i % 2 == 0 else -1)
        tangent = (-math.sin(a), math.cos(a))
        axis = (math.sin(t) * tangent[0], math.sin(t) * tangent[1], -math.cos(t))
        pos = (0.3 * math.cos(a), 0.3 * math.sin(a), 0.0)
        rotors.append(Rotor(pos, axis, "CCW" if i % 2 == 0 else "CW", i))
    return Airframe("tilted hex", tuple(rotors), mass_kg=2.0)


def test_inferred_tilted_axes_from_a_physical_matrix() -> None:
    af = tilted_hex()
    m = np.linalg.pinv(effectiveness(af))  # (n, 6): output x input
    params = custom_params({b: list(m[b]) for b in range(6)}, USE_MOTOR_PARAM=1)
    layout = params_layout(params)
    for glyph, rotor in zip(layout.rotors, af.rotors, strict=True):
        assert glyph.axis == pytest.approx(rotor.axis, abs=1e-3)
        assert glyph.tilt_deg == pytest.approx(20.0, abs=0.05)
        assert glyph.spin == rotor.spin
        hub = np.array(glyph.true_centre)
        expected = np.array(to_page(*rotor.position_m[:2]))
        assert hub / np.linalg.norm(hub) == pytest.approx(expected / 0.3, abs=1e-3)


def test_infer_rotors_gives_lengths_for_a_physical_matrix() -> None:
    af = tilted_hex(0.0)
    m = np.linalg.pinv(effectiveness(af))
    table = Mixer(custom_params({b: list(m[b]) for b in range(6)})).primary
    assert table is not None
    for r, rotor in zip(infer_rotors(table), af.rotors, strict=True):
        # float32 matrix entries: positions (m) within a fraction of a millimetre
        assert r.position[:2] == pytest.approx(rotor.position_m[:2], abs=1e-4)


def test_rotor_without_thrust_is_noted() -> None:
    params = custom_params({0: [0, 0, -1, 0, 0, 1], 1: [0, 0, 0, 0, 0, 0]})
    layout = params_layout(params)
    assert any("rotor1 (out 1)" in n and "position unknown" in n for n in layout.notes)


def test_invalid_primary_cannot_be_drawn() -> None:
    with pytest.raises(PlotError, match="PRIMARY_MIXER = 255"):
        params_layout(ParamSet.empty(), name="board.yaml")


def test_fixed_wing_surfaces() -> None:
    fw = canned_layout("fixedwing")
    assert fw.kind == "fixedwing"
    roles = {s.output: (s.role, s.side) for s in fw.surfaces}
    assert roles == {0: ("aileron", "both"), 1: ("elevator", "centre"), 2: ("rudder", "centre")}
    assert len(fw.surfaces[0].outlines) == 2  # one aileron output, both wings
    (motor,) = fw.rotors
    assert motor.output == 4 and motor.spin is None and motor.label == "rotor0 (out 4, throttle)"
    assert motor.axis == (1.0, 0.0, 0.0) and motor.tilt_deg == pytest.approx(90.0)
    assert any("out 3" in n and "unused" in n for n in fw.notes)


def test_vtail_ruddervators_are_left_and_right() -> None:
    vt = canned_layout("vtail")
    by_out = {s.output: s for s in vt.surfaces}
    assert by_out[1].role == by_out[2].role == "ruddervator"
    assert by_out[1].side == "left" and by_out[2].side == "right"
    assert by_out[1].detail == "out1 = -0.5 Qy + 0.5 Qz"
    assert all(x < 0 for x, _ in by_out[1].outlines[0])
    assert all(x > 0 for x, _ in by_out[2].outlines[0])


def test_classify_surface() -> None:
    assert classify_surface((0.0, 0.2, 0.0)) == "elevator"
    assert classify_surface((0.0, 0.0, -3.0)) == "rudder"
    assert classify_surface((0.5, 0.4, 0.0)) == "elevon"
    assert classify_surface((0.5, 0.0, 0.5)) == "servo"


def test_airframe_layout_to_scale_with_coaxial_and_surfaces() -> None:
    rotors = (
        Rotor((0.3, 0.0, -0.05), (0.0, 0.0, -1.0), "CCW", 0),
        Rotor((0.3, 0.0, 0.05), (0.0, 0.0, -1.0), "CW", 1),
        Rotor((-0.3, 0.2, 0.0), (0.0, 0.0, -1.0), "CW", 2),
    )
    surfaces = (
        Surface("elevon_left", 3, (-0.5, 0.3, 0.0)),
        Surface("elevon_right", 4, (0.5, 0.3, 0.0)),
    )
    af = Airframe("test", rotors, surfaces)
    layout = airframe_layout(af)
    assert layout.to_scale and not layout.inferred
    upper, lower, single = layout.rotors
    assert upper.coaxial == "upper" and lower.coaxial == "lower" and single.coaxial is None
    assert upper.label == "rotor0 (out 0, upper)" and lower.label == "rotor1 (out 1, lower)"
    assert upper.diameter_m == pytest.approx(af.propeller.diameter_m)
    assert single.centre == pytest.approx((0.2, -0.3))
    sides = {s.name: s.side for s in layout.surfaces}
    assert sides == {"elevon_left": "left", "elevon_right": "right"}
    assert layout.body  # a schematic wing for the elevons


@pytest.mark.parametrize(
    "module",
    ["flightmix.plot._geometry", "flightmix.analysis._authority", "flightmix.plot._draw"],
)
def test_doctests(module: str) -> None:
    result = doctest.testmod(importlib.import_module(module))
    assert result.attempted > 0 and result.failed == 0


def test_table_layout_of_canned_table() -> None:
    layout = table_layout(canned_mixer("hex_plus"))
    assert [r.spin for r in layout.rotors] == ["CCW", "CW"] * 3


# Reference section 9, written out independently of flightmix.firmware._canned.LAYOUTS:
# motor number -> (angle from the nose, clockwise, deg; spin seen from above; coaxial upper?).
SECTION_9: dict[str, list[tuple[float, str, bool | None]]] = {
    "quad_plus": [(0, "CCW", None), (90, "CW", None), (180, "CCW", None), (270, "CW", None)],
    "quad_x": [(45, "CCW", None), (135, "CW", None), (225, "CCW", None), (315, "CW", None)],
    "hex_plus": [(60.0 * i, ("CCW", "CW")[i % 2], None) for i in range(6)],
    "hex_x": [(30 + 60.0 * i, ("CCW", "CW")[i % 2], None) for i in range(6)],
    "octo_plus": [(45.0 * i, ("CCW", "CW")[i % 2], None) for i in range(8)],
    "octo_x": [(22.5 + 45.0 * i, ("CCW", "CW")[i % 2], None) for i in range(8)],
    "y6": [(a, s, s == "CCW") for a in (60, 180, 300) for s in ("CCW", "CW")],
    "x8": [(a, s, s == "CCW") for a in (45, 135, 225, 315) for s in ("CCW", "CW")],
}


@pytest.mark.parametrize("name", sorted(SECTION_9))
def test_canned_layouts_against_reference_section_9(name: str) -> None:
    layout = canned_layout(name)
    expected = SECTION_9[name]
    assert [r.number for r in layout.rotors] == list(range(1, len(expected) + 1))
    for r, (angle, spin, upper) in zip(layout.rotors, expected, strict=True):
        assert r.output == r.number - 1  # motor n on output n - 1
        assert r.label.startswith(f"rotor{r.number - 1} (out {r.number - 1}")
        px, py = r.true_centre  # page: right, up
        assert math.degrees(math.atan2(px, py)) % 360 == pytest.approx(angle % 360, abs=1e-9)
        assert r.spin == r.apparent_spin == spin
        if upper is None:
            assert r.coaxial is None
        else:
            assert r.coaxial == ("upper" if upper else "lower")
            assert r.label.endswith(", upper)" if upper else ", lower)")


def test_fixed_wing_outputs_against_reference_section_9() -> None:
    """Fixed wing: 1 aileron, 2 elevator, 3 rudder, 4 unused, 5 throttle."""
    fw = canned_layout("fixedwing")
    assert [(s.output, s.role) for s in fw.surfaces] == [
        (0, "aileron"),
        (1, "elevator"),
        (2, "rudder"),
    ]
    assert [s.label for s in fw.surfaces] == [
        "aileron (out 0)",
        "elevator (out 1)",
        "rudder (out 2)",
    ]
    assert [(r.number, r.output) for r in fw.rotors] == [(5, 4)]


EXAMPLE_AIRFRAMES = ["quad_x", "quad_plus", "hex_x", "hex_tilted", "octo_x", "y6", "x8"]


@pytest.mark.parametrize("name", EXAMPLE_AIRFRAMES)
def test_designed_params_are_drawn_like_their_airframe(name: str) -> None:
    """``flightmix design AIRFRAME`` then ``flightmix plot PARAMS``: the layout inferred from the
    physical matrix is the airframe's, to scale: hubs, discs, axes, spins (seen from above)."""
    from flightmix.design import design_mixer
    from flightmix.formats._flightmix_file import load_airframe

    path = ROOT / "examples" / "airframes" / f"{name}.yaml"
    af = load_airframe(path)
    drawn_af = airframe_layout(af)
    inferred = params_layout(design_mixer(af).params, name=f"{name}.yaml")
    assert inferred.inferred and inferred.to_scale
    assert "to scale" in inferred.subtitle
    assert [r.output for r in inferred.rotors] == [r.output for r in drawn_af.rotors]
    for k, (got, want) in enumerate(zip(inferred.rotors, drawn_af.rotors, strict=True)):
        assert got.label.startswith(f"rotor{k} (out {want.output}")
        assert want.label.startswith(f"{af.rotors[k].name or f'rotor{k}'} (out {want.output}")
        assert got.true_centre == pytest.approx(want.true_centre, abs=1e-4)
        assert got.centre == pytest.approx(want.centre, abs=1e-4)
        assert got.diameter_m == pytest.approx(want.diameter_m, rel=1e-6)
        assert got.axis == pytest.approx(want.axis, abs=1e-4)
        assert got.spin == want.spin and got.apparent_spin == want.apparent_spin
        # coaxial pairs are found (their order is not in the matrix)
        assert (got.coaxial is None) == (want.coaxial is None)


def test_normalised_design_is_drawn_at_nominal_size() -> None:
    from flightmix.design import design_mixer
    from flightmix.formats._flightmix_file import load_airframe

    af = load_airframe(ROOT / "examples" / "airframes" / "octo_x.yaml")
    layout = params_layout(design_mixer(af, normalised=True).params)
    assert not layout.to_scale and "directions, not distances" in layout.subtitle
    reach = max(math.hypot(*r.true_centre) for r in layout.rotors)
    assert reach == pytest.approx(NOMINAL_ARM_M)
    assert [r.spin for r in layout.rotors] == [r.spin for r in af.rotors]


@pytest.mark.parametrize(
    ("values", "message"),
    [
        ({}, "drives no motor or servo"),  # a fresh custom mixer: every output AUX
        ({"PRI_MIXER_OUT_0": 3}, "drives no motor or servo"),  # GPIO only
        ({"PRI_MIXER_OUT_0": 2, "PRI_MIXER_OUT_1": 2}, "zero for every motor and servo"),
    ],
)
def test_custom_mixer_without_motors_cannot_be_drawn(
    values: dict[str, object], message: str
) -> None:
    params = ParamSet.from_mapping({"PRIMARY_MIXER": 11, **values})
    with pytest.raises(PlotError, match=f"^board.yaml: .*{message}"):
        params_layout(params, name="board.yaml")


def test_servo_only_custom_mixer_is_drawn() -> None:
    params = custom_params({0: [0, 0, 0, 1, 0, 0]}, PRI_MIXER_OUT_0=1)
    layout = params_layout(params)
    assert not layout.rotors and [s.role for s in layout.surfaces] == ["aileron"]
