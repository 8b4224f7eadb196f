"""Conversions between airframe formats: round trips, known frames of each tool, errors."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from flightmix import canned_mixer, design_mixer
from flightmix.cli import main
from flightmix.design import Airframe
from flightmix.errors import FlightmixError, FormatError
from flightmix.formats import _flightmix_file as flightmix_file
from flightmix.formats._convert import FORMATS, convert_text, detect, read_as
from flightmix.formats._flightmix_file import loads_airframe
from flightmix.model._airframe import AirframeError

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples" / "airframes").glob("*.yaml"))
DATA = Path(__file__).resolve().parent / "data"
NAMES = [p.stem for p in EXAMPLES]

#: What each format keeps of an airframe: "exact" geometry in metres (within float precision),
#: "float32" (PX4 files hold float32), or "proportions" (factor tables: positions up to scale).
KEEPS = {
    "flightmix": "exact",
    "roscopter": "exact",
    "rosflight-sim": "exact",
    "px4": "float32",
    "ardupilot": "proportions",
    "betaflight": "proportions",
    "rosflight": "float32",
}
#: Formats holding lift rotors only (no surfaces, no pushers).
LIFT_ONLY = {"rosflight-sim", "ardupilot", "betaflight"}


def _load(path: Path) -> Airframe:
    return loads_airframe(path.read_text(), str(path), default_name=path.stem).checked()


def _kept_rotors(af: Airframe, fmt: str) -> list[tuple[int, str, tuple[float, ...]]]:
    """(output, spin, position) of the rotors the format keeps, by output."""
    rotors = sorted(af.rotors, key=lambda r: r.output)
    if fmt in LIFT_ONLY:
        rotors = [r for r in rotors if r.axis[2] <= -0.5]
    if fmt in ("rosflight-sim", "ardupilot", "betaflight"):
        pos = [(r.position_m[0], r.position_m[1], 0.0) for r in rotors]
    elif fmt == "rosflight":  # a mixer knows the position across the thrust, not along it
        pos = []
        for r in rotors:
            p, e = np.array(r.position_m), np.array(r.axis)
            pos.append(tuple(float(c) for c in p - (p @ e) * e))
    else:
        pos = [r.position_m for r in rotors]
    return [(r.output, r.spin, p) for r, p in zip(rotors, pos, strict=True)]


def _expect_refusal(af: Airframe, fmt: str) -> str | None:
    """Why ``fmt`` cannot hold ``af`` at all (the conversion must then fail cleanly)."""
    lift = sorted(r.output for r in af.rotors if r.axis[2] <= -0.5)
    if fmt in LIFT_ONLY and not lift:
        return "no lift rotor"
    if fmt in ("rosflight-sim", "betaflight") and lift != list(range(len(lift))):
        return "rotors not on outputs 0..n-1"
    if fmt == "roscopter" and sorted(r.output for r in af.rotors) != list(range(len(af.rotors))):
        return "rotors not on outputs 0..n-1"
    return None


# -- the flightmix writer --------------------------------------------------------------------
@pytest.mark.parametrize("path", EXAMPLES, ids=NAMES)
def test_flightmix_writer_reads_back_identically(path: Path) -> None:
    raw = loads_airframe(path.read_text(), str(path), default_name=path.stem)
    for af in (raw, raw.checked()):
        back = loads_airframe(flightmix_file.dumps_airframe(af), str(path), default_name="x")
        assert back == af


# -- round trips -----------------------------------------------------------------------------
@pytest.mark.parametrize("fmt", list(FORMATS))
@pytest.mark.parametrize("path", EXAMPLES, ids=NAMES)
def test_round_trip(path: Path, fmt: str) -> None:
    af = _load(path)
    why = _expect_refusal(af, fmt)
    text = flightmix_file.dumps_airframe(af)
    if why is not None:
        with pytest.raises(FlightmixError) as info:
            convert_text(text, str(path), to=fmt)
        assert "\n" not in str(info.value)
        return
    there = convert_text(text, str(path), to=fmt)
    back = convert_text(there.text, f"converted.{fmt}", to="flightmix", from_=fmt).airframe
    assert detect(there.text, "x") == fmt
    want = _kept_rotors(af, fmt)
    got = [(r.output, r.spin, r.position_m) for r in sorted(back.rotors, key=lambda r: r.output)]
    assert [(o, s) for o, s, _ in got] == [(o, s) for o, s, _ in want]
    w = np.array([p for _, _, p in want])
    g = np.array([p for _, _, p in got])
    if KEEPS[fmt] == "proportions":
        w = w / np.linalg.norm(w[:, :2], axis=1).max()
        g = g / np.linalg.norm(g[:, :2], axis=1).max()
    tol = 1e-9 if KEEPS[fmt] == "exact" else 1e-6
    if fmt == "rosflight" and af.surfaces:
        tol = 2e-3  # motors weighed against servos at 1.225 kg/m^3 (the file has no density)
    assert np.allclose(g, w, atol=tol * max(1.0, float(np.abs(w).max()))), (g, w)
    if fmt not in LIFT_ONLY:
        axes_w = np.array([r.axis for r in sorted(af.rotors, key=lambda r: r.output)])
        axes_g = np.array([r.axis for r in sorted(back.rotors, key=lambda r: r.output)])
        assert np.allclose(axes_g, axes_w, atol=1e-6)
    if fmt in ("flightmix", "roscopter", "rosflight-sim", "rosflight"):
        for name in ("battery_max_v", "air_density"):
            if fmt == "rosflight" and name == "air_density":
                continue
            assert math.isclose(getattr(back, name), getattr(af, name), rel_tol=1e-6), name
        assert math.isclose(back.propeller.ct, af.propeller.ct, rel_tol=1e-6)
        assert math.isclose(back.motor.kv_v_s_per_rad, af.motor.kv_v_s_per_rad, rel_tol=1e-6)
    if fmt != "flightmix":
        assert there.lost, "every other format loses something, and says so"
    if fmt == "flightmix":
        assert back == replace(af, source=back.source)


def test_every_conversion_loss_is_reported(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "qp.params"
    code = main(
        ["convert", str(ROOT / "examples/airframes/quadplane.yaml"), "-o", str(out), "--json"]
    )
    stdout, err = capsys.readouterr()
    assert code == 0, err
    report = json.loads(stdout)
    assert report["from"] == "flightmix" and report["to"] == "px4"
    assert any("surfaces (aileron, elevator, rudder)" in x for x in report["lost"])
    for item in report["lost"]:
        assert f"flightmix: warning: lost in conversion: {item}" in err
    assert "CA_ROTOR_COUNT\t5\t6" in out.read_text()


# -- known frames from each tool's own documentation ------------------------------------------
def _designed(af: Airframe, outputs: dict[int, int]) -> np.ndarray:
    mapped = replace(af, rotors=tuple(replace(r, output=outputs[r.output]) for r in af.rotors))
    return np.asarray(design_mixer(mapped.checked(), normalised=True).table.matrix)


@pytest.mark.parametrize(
    ("file", "canned", "outputs"),
    [
        # PX4 quad X: Motor1 front right, 2 back left, 3 front left, 4 back right.
        ("px4_generic_quad_x.params", "quad_x", {0: 0, 1: 2, 2: 3, 3: 1}),
        # ArduPilot hexa X: motors at 90, -90, -30, 150, 30, -150 degrees.
        ("ardupilot_hexa_x.param", "hex_x", {0: 1, 1: 4, 2: 5, 3: 2, 4: 0, 5: 3}),
        # Betaflight quad X: rear right, front right, rear left, front left.
        ("betaflight_quadx_mmix.txt", "quad_x", {0: 1, 1: 0, 2: 2, 3: 3}),
        # rosflight_sim's default multirotor: its rotor i is the firmware's quad X output i.
        ("rosflight_sim_multirotor_dynamics.yaml", "quad_x", {0: 0, 1: 1, 2: 2, 3: 3}),
    ],
)
def test_known_frames_design_into_the_canned_mixer(
    file: str, canned: str, outputs: dict[int, int]
) -> None:
    path = DATA / file
    _, read = read_as(path.read_text(), str(path))
    got = _designed(read.airframe, outputs)
    want = np.asarray(canned_mixer(canned).matrix)
    assert np.allclose(got, want, atol=1e-3), (got[:6, :6], want[:6, :6])


def test_betaflight_builtin_name_gives_the_same_table() -> None:
    mmix = read_as((DATA / "betaflight_quadx_mmix.txt").read_text(), "a", "betaflight")[1]
    named = read_as("mixer QUADX\n", "b", "betaflight")[1]
    assert named.airframe.rotors == mmix.airframe.rotors
    reversed_ = read_as("mixer QUADX\nset yaw_motors_reversed = ON\n", "c", "betaflight")[1]
    assert [r.spin for r in reversed_.airframe.rotors] == [
        "CCW" if r.spin == "CW" else "CW" for r in named.airframe.rotors
    ]


def test_rosflight_sim_default_file_carries_its_constants() -> None:
    path = DATA / "rosflight_sim_multirotor_dynamics.yaml"
    _, read = read_as(path.read_text(), str(path))
    af = read.airframe
    assert af.propeller.diameter_m == 0.381 and af.motor.kv_v_s_per_rad == 0.028937
    assert [r.spin for r in af.rotors] == ["CCW", "CW", "CCW", "CW"]
    # The advance-ratio polynomials, the inertia and the body drag are airframe fields now.
    raw = {k: read.extras[k] for k in ("CT_1", "CT_2", "CQ_1", "CQ_2", "CD", "A_c")}
    assert af.propeller.ct_poly == (af.propeller.ct, raw["CT_1"], raw["CT_2"])
    assert af.propeller.cq_poly == (af.propeller.cq, raw["CQ_1"], raw["CQ_2"])
    assert af.inertia_kg_m2 is None  # this file has no /standalone_dynamics block
    assert af.body_drag_area_m2 == raw["CD"] * raw["A_c"]
    assert not any("advance-ratio" in x or "inertia" in x for x in read.lost)
    # induced drag and ground effect are airframe fields too (issue 25)
    assert af.induced_drag_s_per_m == read.extras["CD_induced"]
    assert af.ground_effect_n == tuple(read.extras["ground_effect"])
    assert not any("CD_induced" in x or "ground_effect" in x for x in read.lost)
    assert any("rotor_positions" in w for w in read.warnings)
    # Through a flightmix airframe file and back, the simulator's constants survive.
    as_flightmix = convert_text(path.read_text(), str(path), to="flightmix")
    sim_again = convert_text(as_flightmix.text, "af.yaml", to="rosflight-sim", from_="flightmix")
    back = read_as(sim_again.text, "back.yaml", "rosflight-sim")[1]
    for key in ("CT_1", "CT_2", "CQ_1", "CQ_2"):
        assert math.isclose(back.extras[key], read.extras[key], rel_tol=1e-12), key
    assert math.isclose(back.extras["CD"] * back.extras["A_c"], raw["CD"] * raw["A_c"])
    # Written back as rosflight_sim, the terms the airframe cannot hold survive.
    again = convert_text(path.read_text(), str(path), to="rosflight-sim")
    reread = read_as(again.text, "again.yaml", "rosflight-sim")[1]
    assert reread.extras["CT_1"] == read.extras["CT_1"]
    assert reread.extras["ground_effect"] == read.extras["ground_effect"]


def test_rosflight_sim_inertia_is_the_airframe_tensor() -> None:
    path = ROOT / "examples/airframes/quad_x.yaml"
    af = _load(path)
    assert af.inertia_kg_m2 is not None
    sim = convert_text(path.read_text(), str(path), to="rosflight-sim")
    assert not any("inertia" in w for w in sim.warnings)
    back = read_as(sim.text, "sim.yaml", "rosflight-sim")[1].airframe
    assert back.inertia_kg_m2 == af.inertia_kg_m2
    assert math.isclose(back.body_drag_area_m2, af.body_drag_area_m2, rel_tol=1e-12)


def test_rosflight_sim_file_from_the_roscopter_airframe() -> None:
    path = ROOT / "examples/airframes/roscopter_multirotor_frame_config.yaml"
    af = _load(path)
    conv = convert_text(path.read_text(), str(path), to="rosflight-sim")
    assert conv.source_format == "roscopter"
    _, back = read_as(conv.text, "sim.yaml", "rosflight-sim")
    sim = back.airframe
    assert sim.propeller == af.propeller  # CT_0, CQ_0, D_prop: the airframe's own
    assert sim.motor == af.motor  # KQ, R_motor, I_0
    assert sim.battery_max_v == af.battery_max_v and sim.mass_kg == af.mass_kg
    assert sim.air_density == af.air_density
    for r0, r1 in zip(af.rotors, sim.rotors, strict=True):
        assert np.allclose(r0.position_m, r1.position_m, atol=1e-12) and r0.spin == r1.spin
    assert "num_rotors: 4" in conv.text and "rotor_rotation_directions: [-1, 1, -1, 1]" in conv.text
    assert any("inertia" in w for w in conv.warnings)


def test_rosflight_params_read_canned_and_say_when_not(tmp_path: Path) -> None:
    hex_params = "- {name: PRIMARY_MIXER, type: 6, value: 4}\n"
    af = read_as(hex_params, "hex.yaml", "rosflight")[1].airframe
    got = np.asarray(design_mixer(af.checked(), normalised=True).table.matrix)
    assert np.allclose(got, np.asarray(canned_mixer("hex_x").matrix), atol=1e-3)
    with pytest.raises(FormatError, match=r"PRIMARY_MIXER: 9 .* no rotor geometry"):
        read_as("- {name: PRIMARY_MIXER, type: 6, value: 9}\n", "fw.yaml", "rosflight")


# -- detection and the command -----------------------------------------------------------------
def test_detection_asks_for_from_when_it_cannot_tell(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "odd.txt"
    src.write_text("hello: world\n")
    code = main(["convert", str(src), "-o", str(tmp_path / "x.yaml"), "--to", "flightmix"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith(f"flightmix: error: {src}: cannot tell the format") and "--from" in err
    assert err.count("\n") == 1


def test_never_overwrites_without_force(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "q.lua"
    out.write_text("keep\n")
    src = str(ROOT / "examples/airframes/quad_x.yaml")
    assert main(["convert", src, "-o", str(out)]) == 2
    assert "exists; use --force" in capsys.readouterr().err and out.read_text() == "keep\n"
    assert main(["convert", src, "-o", str(out), "--force"]) == 0
    assert "MotorsMatrix:add_motor_raw(0, " in out.read_text()


# -- malformed files of each format: exit 2, one line naming file, line and field ------------
ROSCOPTER = (ROOT / "examples/airframes/roscopter_multirotor_frame_config.yaml").read_text()
MALFORMED = {
    "flightmix": (
        "mass_kg: 1\nbattery_max_v: 12\npropeller: {diameter_m: 0.2, ct: 0.1, cq: 0.01}\n"
        "motor: {resistance_ohm: 0.1, kv_v_s_per_rad: 0.01, no_load_current_a: 0.5}\n"
        "rotors:\n  - {output: 0, spin: up, position_m: [0, 0, 0]}\n",
        ":6: rotors[0].spin",
    ),
    "roscopter": (
        ROSCOPTER.replace("  - [-0.2298, -0.2298, 0]\n", ""),
        ":24: motor_positions: 3 entries but num_motors is 4",
    ),
    "rosflight-sim": (
        "/x:\n  ros__parameters:\n    num_rotors: 4\n    rotor_dists: [1.0]\n"
        "    rotor_radial_angles: [0.0]\n    rotor_rotation_directions: [1]\n"
        "    CT_0: 0.1\n    CQ_0: 0.01\n    D_prop: 0.2\n    V_max: 12.0\n"
        "    R_motor: 0.1\n    I_0: 0.5\n    KQ: 0.01\n",
        ":4: rotor_dists: 1 entries but num_rotors is 4",
    ),
    "px4": (
        "1\t1\tCA_ROTOR_COUNT\t4\t6\n1\t1\tCA_ROTOR0_PX\tabc\t9\n",
        ":2: CA_ROTOR0_PX: expected a number",
    ),
    "ardupilot": ("FRAME_CLASS,1\nFRAME_TYPE,99\n", ":2: FRAME_CLASS/FRAME_TYPE: 1/99"),
    "betaflight": ("mmix reset\nmmix 0 1.0 -1.0 x 1.0\n", ":2: mmix 0 pitch: expected a number"),
    "rosflight": ("- {name: PRIMARY_MIXER, type: 6, value: 4.5}\n", ":1: PRIMARY_MIXER"),
}


@pytest.mark.parametrize("fmt", list(MALFORMED))
def test_malformed_file_is_one_line_exit_2(
    fmt: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text, expected = MALFORMED[fmt]
    src = tmp_path / f"bad-{fmt}.txt"
    src.write_text(text)
    out = tmp_path / "out.yaml"
    code = main(["convert", str(src), "-o", str(out), "--from", fmt, "--to", "flightmix"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"flightmix: error: {src}{expected}"), err
    assert not out.exists()


def test_lua_malformed_call(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match=r"x\.lua:2: add_motor_raw: arguments must be numbers"):
        read_as("-- frame\nMotorsMatrix:add_motor_raw(0, a, 1, 1, 1)\n", "x.lua", "ardupilot")


def test_uncontrollable_lift_rotors_are_refused_for_factor_formats() -> None:
    text = (ROOT / "examples/airframes/quad_x.yaml").read_text().replace("spin: CW", "spin: CCW")
    with pytest.raises(AirframeError, match="no yaw"):
        convert_text(text, "all-ccw.yaml", to="betaflight")


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
@pytest.mark.parametrize("path", EXAMPLES, ids=NAMES)
def test_designed_parameter_file_reads_back_into_the_same_mixer(
    path: Path, normalised: bool
) -> None:
    from flightmix.params._paramfile import dumps_params

    af = _load(path)
    if not normalised and (af.air_density != 1.225 or any(r.propeller for r in af.rotors)):
        pytest.skip("the physical matrix depends on the air density, which is not a parameter")
    if normalised and (af.surfaces or any(r.axis[2] > -1 + 1e-9 for r in af.rotors)):
        pytest.skip("a normalised mixer's per-axis units are not in the file: approximate")
    design = design_mixer(af, normalised=normalised)
    text = dumps_params(design.params)
    back = read_as(text, f"{path.stem}-board.yaml")[1].airframe.checked()
    again = design_mixer(back, normalised=normalised)
    want = np.asarray(design.table.matrix, dtype=np.float64)
    got = np.asarray(again.table.matrix, dtype=np.float64)
    assert np.allclose(got, want, rtol=1e-5, atol=1e-6 * float(np.abs(want).max()))
    assert again.table.output_types == design.table.output_types


@pytest.mark.parametrize("example", ["quadplane.yaml", "fixedwing_aetr.yaml", "vtail.yaml"])
def test_px4_keeps_control_surfaces(example: str) -> None:
    """Surfaces go to CA_SV_CSn (custom type, torques scaled so the largest is 1) on
    PWM_MAIN_FUNCk = 201 + n, and come back on the same outputs with the same directions."""
    path = ROOT / "examples" / "airframes" / example
    af = _load(path)
    there = convert_text(path.read_text(), str(path), to="px4")
    frame = 2 if any(r.axis[2] < -0.7 for r in af.rotors) else 1
    assert f"CA_AIRFRAME\t{frame}\t6" in there.text
    assert f"CA_SV_CS_COUNT\t{len(af.surfaces)}\t6" in there.text
    scale = max(abs(c) for s in af.surfaces for c in s.torque_per_unit)
    # flightmix's comment line carries the scale; a file without it (QGroundControl's save)
    # comes back in PX4's unitless scalings, the ratios kept
    bare = "".join(ln + "\n" for ln in there.text.splitlines() if not ln.startswith("#"))
    for text, unit in ((there.text, scale), (bare, 1.0)):
        back = convert_text(text, "x.params", to="flightmix", from_="px4").airframe
        assert [s.output for s in back.surfaces] == sorted(s.output for s in af.surfaces)
        for s, b in zip(sorted(af.surfaces, key=lambda s: s.output), back.surfaces, strict=True):
            want = np.array(s.torque_per_unit) / scale * unit
            assert np.allclose(b.torque_per_unit, want, rtol=1e-6)
    assert any("unitless scalings" in x for x in there.lost)


def test_px4_surface_on_a_motor_output_is_refused() -> None:
    text = (
        "1\t1\tCA_AIRFRAME\t1\t6\n1\t1\tCA_ROTOR_COUNT\t1\t6\n1\t1\tCA_ROTOR0_PX\t0.1\t9\n"
        "1\t1\tCA_ROTOR0_PY\t0\t9\n1\t1\tCA_ROTOR0_AX\t1\t9\n1\t1\tCA_ROTOR0_AZ\t0\t9\n"
        "1\t1\tCA_SV_CS_COUNT\t1\t6\n1\t1\tPWM_MAIN_FUNC1\t201\t6\n"
    )
    with pytest.raises(FormatError, match=r"x.params:8: PWM_MAIN_FUNC1: Servo 1 on output 1"):
        convert_text(text, "x.params", to="flightmix", from_="px4")
