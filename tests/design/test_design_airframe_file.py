"""Airframe files: the flightmix format, roscopter's frame config, and one-line located errors."""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from flightmix.design import Airframe, AirframeError, Motor, Rotor, design_mixer
from flightmix.formats._flightmix_file import load_airframe, loads_airframe

EXAMPLE_NAMES = [
    "quad_x",
    "quad_plus",
    "hex_x",
    "octo_x",
    "y6",
    "x8",
    "hex_tilted",
    "fixedwing_aetr",
    "vtail",
    "fixedwing_sim",
    "quadplane",
    "roscopter_multirotor_frame_config",
]

BASE = """\
name: test-quad
mass_kg: 1.5
battery_max_v: 16.8
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, position_m: [0.2, 0.2, 0], spin: CCW}
  - {output: 1, position_m: [-0.2, 0.2, 0], spin: CW}
  - {output: 2, position_m: [-0.2, -0.2, 0], spin: CCW}
  - {output: 3, position_m: [0.2, -0.2, 0], spin: CW}
"""

ROSCOPTER = """\
num_motors: 4
motor_positions: [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]]
motor_orientations: [[0, 0, -1], [0, 0, -1], [0, 0, -1], [0, 0, -1]]
motor_directions: [-1, 1, -1, 1]
vehicle_mass: 3.5
motor_resistance: 0.085
air_density: 1.225
motor_kv: 0.02894
no_load_current: 1.01
prop_diameter: 0.381
max_voltage: 25.0
prop_ct: 0.075
prop_cq: 0.0045
"""


def test_every_example_is_listed_and_designs(airframes_dir: Path) -> None:
    on_disk = sorted(p.stem for p in airframes_dir.glob("*.yaml"))
    assert on_disk == sorted(EXAMPLE_NAMES)
    for name in EXAMPLE_NAMES:
        for normalised in (False, True):
            d = design_mixer(load_airframe(airframes_dir / f"{name}.yaml"), normalised=normalised)
            assert d.controllability.identity_error < 1e-9, name
            assert {"Qx", "Qy", "Qz"} <= set(d.controllability.controlled), name


def test_flightmix_format_fields(tmp_path: Path) -> None:
    text = BASE.replace(
        "  - {output: 3, position_m: [0.2, -0.2, 0], spin: CW}",
        "  - {output: 7, arm_m: 0.2828427125, angle_deg: 315, z_m: -0.01, spin: cw, "
        "pwm_rate_hz: 400, name: front_left}",
    )
    path = tmp_path / "quad.yaml"
    path.write_text(text)
    af = load_airframe(path)
    assert af.name == "test-quad" and af.source == str(path)
    assert af.mass_kg == 1.5 and af.battery_max_v == 16.8 and af.air_density == 1.225
    assert af.propeller.diameter_m == pytest.approx(0.254)
    assert af.motor.kv_v_s_per_rad == pytest.approx(60 / (2 * math.pi * 920))
    r = af.rotors[3]
    assert r.output == 7 and r.spin == "CW" and r.pwm_rate_hz == 400 and r.name == "front_left"
    assert r.position_m == pytest.approx((0.2, -0.2, -0.01))
    assert r.axis == (0.0, 0.0, -1.0)
    assert af.lines["rotors[3].spin"] == 10
    assert af.lines["mass_kg"] == 2


def test_name_defaults_to_file_stem(tmp_path: Path) -> None:
    path = tmp_path / "my-frame.yaml"
    path.write_text(BASE.replace("name: test-quad\n", ""))
    assert load_airframe(path).name == "my-frame"


def test_per_rotor_propeller_and_motor() -> None:
    text = BASE.replace(
        "  - {output: 3, position_m: [0.2, -0.2, 0], spin: CW}",
        "  - {output: 3, position_m: [0.2, -0.2, 0], spin: CW,\n"
        "     propeller: {diameter_m: 0.3, ct: 0.1, cq: 0.006},\n"
        "     motor: {resistance_ohm: 0.2, kv_v_s_per_rad: 0.02, no_load_current_a: 1}}",
    )
    af = loads_airframe(text, "quad.yaml")
    assert af.rotor_propeller(3).diameter_m == 0.3
    assert af.rotor_motor(3) == Motor(0.2, 0.02, 1.0)
    assert af.rotor_propeller(0) is af.propeller


def test_roscopter_config_is_read_as_is() -> None:
    af = loads_airframe(ROSCOPTER, "frame.yaml", default_name="frame")
    assert af.name == "frame"
    assert [r.spin for r in af.rotors] == ["CCW", "CW", "CCW", "CW"]  # d = -1 is CCW from above
    assert [r.output for r in af.rotors] == [0, 1, 2, 3]
    assert af.mass_kg == 3.5 and af.battery_max_v == 25.0
    assert af.motor.kv_v_s_per_rad == 0.02894  # SI units, not rpm/V
    assert af.propeller.ct == 0.075 and af.propeller.cq == 0.0045


def test_roscopter_orientation_is_normalised_with_a_warning() -> None:
    text = ROSCOPTER.replace("[[0, 0, -1], [0, 0, -1],", "[[0, 0, -2], [0, 0, -1],")
    af = loads_airframe(text, "frame.yaml")
    assert af.rotors[0].axis == (0.0, 0.0, -1.0)
    assert any("motor_orientations[0]" in w and "normalised" in w for w in af.warnings)
    assert any("motor_orientations[0]" in w for w in design_mixer(af).warnings)


def test_roscopter_unknown_key_is_a_warning() -> None:
    af = loads_airframe(ROSCOPTER + "frame_name: test\n", "frame.yaml")
    assert any("frame_name" in w for w in af.warnings)


def test_flightmix_axis_normalised_with_warning() -> None:
    text = BASE.replace("[0.2, -0.2, 0], spin: CW}", "[0.2, -0.2, 0], axis: [0, 0, -3], spin: CW}")
    d = design_mixer(loads_airframe(text, "quad.yaml"))
    assert d.airframe.rotors[3].axis == (0.0, 0.0, -1.0)
    warning = next(w for w in d.warnings if "rotors[3].axis" in w)
    assert warning.startswith("quad.yaml:10: rotors[3].axis: not a unit vector (norm 3)")


# -- bad input: one line naming file (and line) and field ------------------------------------
BAD_FLIGHTMIX = [
    ("missing mass", lambda t: t.replace("mass_kg: 1.5\n", ""), r"^quad\.yaml: mass_kg: missing"),
    (
        "missing spin",
        lambda t: t.replace("[-0.2, 0.2, 0], spin: CW}", "[-0.2, 0.2, 0]}"),
        r"^quad\.yaml:8: rotors\[1\]: missing field 'spin'",
    ),
    (
        "bad spin",
        lambda t: t.replace("[-0.2, -0.2, 0], spin: CCW}", "[-0.2, -0.2, 0], spin: 'cw?'}"),
        r"^quad\.yaml:9: rotors\[2\]\.spin: expected CCW or CW \(seen from above\), got 'cw\?'$",
    ),
    (
        "numeric spin",
        lambda t: t.replace("[-0.2, -0.2, 0], spin: CCW}", "[-0.2, -0.2, 0], spin: -1}"),
        r"^quad\.yaml:9: rotors\[2\]\.spin: expected CCW or CW",
    ),
    (
        "zero axis",
        lambda t: t.replace(
            "[0.2, -0.2, 0], spin: CW}", "[0.2, -0.2, 0], axis: [0, 0, 0], spin: CW}"
        ),
        r"^quad\.yaml:10: rotors\[3\]\.axis: is a zero vector",
    ),
    (
        "short position",
        lambda t: t.replace("[0.2, 0.2, 0]", "[0.2, 0.2]"),
        r"^quad\.yaml:7: rotors\[0\]\.position_m: expected 3 numbers \[x, y, z\], got 2",
    ),
    (
        "output used twice",
        lambda t: t.replace("output: 3", "output: 1"),
        r"^quad\.yaml:10: rotors\[3\]\.output: output 1 is already used by rotors\[1\]",
    ),
    (
        "output out of range",
        lambda t: t.replace("output: 3", "output: 10"),
        r"^quad\.yaml:10: rotors\[3\]\.output: expected an output channel 0\.\.9, got 10",
    ),
    (
        "more than 10 outputs",
        lambda t: (
            t
            + "".join(
                f"  - {{output: {i}, position_m: [0.1, 0.{i}, 0], spin: CW}}\n"
                for i in range(4, 11)
            )
        ),
        r"^quad\.yaml:6: rotors: 11 rotors and 0 surfaces: the mixer has at most 10 outputs",
    ),
    (
        "unknown field",
        lambda t: t.replace("ct: 0.11", "c_t: 0.11"),
        r"^quad\.yaml:4: propeller\.c_t: unknown field of a propeller; did you mean 'ct'\?",
    ),
    (
        "text for a number",
        lambda t: t.replace("mass_kg: 1.5", "mass_kg: heavy"),
        r"^quad\.yaml:2: mass_kg: expected a number, got 'heavy'",
    ),
    (
        "negative mass",
        lambda t: t.replace("mass_kg: 1.5", "mass_kg: -1"),
        r"^quad\.yaml:2: mass_kg: expected a positive number \(kg\), got -1",
    ),
    (
        "zero diameter",
        lambda t: t.replace("diameter_in: 10", "diameter_m: 0"),
        r"^quad\.yaml:4: propeller\.diameter_m: expected a positive number",
    ),
    (
        "both kv forms",
        lambda t: t.replace("kv_rpm_per_v: 920", "kv_rpm_per_v: 920, kv_v_s_per_rad: 0.01"),
        r"^quad\.yaml:5: motor\.kv_rpm_per_v: give kv_v_s_per_rad or kv_rpm_per_v, not both",
    ),
    (
        "duplicate key",
        lambda t: t + "mass_kg: 2\n",
        r"^quad\.yaml:11: mass_kg: given twice \(first at line 2\)",
    ),
    (
        "bad pwm rate",
        lambda t: t.replace("spin: CCW}", "spin: CCW, pwm_rate_hz: 0}", 1),
        r"^quad\.yaml:7: rotors\[0\]\.pwm_rate_hz: expected a PWM rate",
    ),
    (
        "malformed yaml",
        lambda t: t.replace("rotors:\n", "rotors: [\n"),
        r"^quad\.yaml:\d+: malformed YAML",
    ),
    (
        "every rotor the same way",
        lambda t: t.replace("spin: CW}", "spin: CCW}"),
        r"^quad\.yaml:6: rotors\[\*\]\.spin: cannot be controlled: every rotor spins CCW "
        r"\(seen from above\).*no yaw \(Qz\)",
    ),
    (
        "rotors on one line",
        lambda t: (
            re.sub(r"position_m: \[[^\]]*\]", "position_m: [0.2, 0, 0]", t, count=1)
            .replace("[-0.2, 0.2, 0]", "[-0.2, 0, 0]")
            .replace("[-0.2, -0.2, 0]", "[0.4, 0, 0]")
            .replace("[0.2, -0.2, 0]", "[-0.4, 0, 0]")
        ),
        r"^quad\.yaml:6: rotors\[\*\]\.position_m: cannot be controlled: all rotors lie on one "
        r"line.*roll \(Qx\)",
    ),
]


@pytest.mark.parametrize(
    ("edit", "pattern"), [b[1:] for b in BAD_FLIGHTMIX], ids=[b[0] for b in BAD_FLIGHTMIX]
)
def test_bad_airframe_file(edit, pattern) -> None:  # type: ignore[no-untyped-def]
    text = edit(BASE)
    with pytest.raises(AirframeError) as info:
        design_mixer(loads_airframe(text, "quad.yaml"))
    message = str(info.value)
    assert "\n" not in message
    assert re.search(pattern, message), message


BAD_ROSCOPTER = [
    (
        "lengths disagree",
        lambda t: t.replace("motor_directions: [-1, 1, -1, 1]", "motor_directions: [-1, 1, -1]"),
        r"^frame\.yaml:4: motor_directions: 3 entries but num_motors is 4$",
    ),
    (
        "direction not +-1",
        lambda t: t.replace("motor_directions: [-1, 1, -1, 1]", "motor_directions: [-1, 1, 0, 1]"),
        r"^frame\.yaml:4: motor_directions\[2\]: expected -1 \(CCW seen from above\) or 1 \(CW\), "
        r"got 0$",
    ),
    (
        "missing key",
        lambda t: t.replace("prop_cq: 0.0045\n", ""),
        r"^frame\.yaml: prop_cq: missing",
    ),
    (
        "too many motors",
        lambda t: t.replace("num_motors: 4", "num_motors: 11"),
        r"^frame\.yaml:1: num_motors: expected 1\.\.10 motors",
    ),
    (
        "zero orientation",
        lambda t: t.replace("[[0, 0, -1], [0, 0, -1],", "[[0, 0, -1], [0, 0, 0],"),
        r"^frame\.yaml:3: motor_orientations\[1\]: is a zero vector",
    ),
    (
        "negative mass (the model's check, at roscopter's key and line)",
        lambda t: t.replace("vehicle_mass: 3.5", "vehicle_mass: -1"),
        r"^frame\.yaml:5: vehicle_mass: expected a positive number \(kg\), got -1$",
    ),
    (
        "negative torque coefficient",
        lambda t: t.replace("prop_cq: 0.0045", "prop_cq: -0.0045"),
        r"^frame\.yaml:13: prop_cq: expected a number >= 0 \(torque coefficient\), got -0\.0045$",
    ),
    (
        "every rotor the same way",
        lambda t: t.replace("motor_directions: [-1, 1, -1, 1]", "motor_directions: [1, 1, 1, 1]"),
        r"^frame\.yaml:2: rotors\[\*\]\.spin: cannot be controlled: every rotor spins CW",
    ),
]


@pytest.mark.parametrize(
    ("edit", "pattern"), [b[1:] for b in BAD_ROSCOPTER], ids=[b[0] for b in BAD_ROSCOPTER]
)
def test_bad_roscopter_file(edit, pattern) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(AirframeError) as info:
        design_mixer(loads_airframe(edit(ROSCOPTER), "frame.yaml"))
    assert re.search(pattern, str(info.value)), str(info.value)


def test_unreadable_file(tmp_path: Path) -> None:
    with pytest.raises(AirframeError, match=r"nope\.yaml: cannot read"):
        load_airframe(tmp_path / "nope.yaml")
    (tmp_path / "list.yaml").write_text("- 1\n- 2\n")
    with pytest.raises(AirframeError, match=r"list\.yaml:1: expected a mapping"):
        load_airframe(tmp_path / "list.yaml")


# -- the Python API ---------------------------------------------------------------------------
def test_api_errors_name_the_field() -> None:
    quad = Airframe.from_lists(
        [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]], ["CCW", "CW", "CCW", "CW"]
    )
    with pytest.raises(AirframeError, match=r"^spins: 3 entries but positions_m has 4"):
        Airframe.from_lists([[0, 0, 0]] * 4, ["CCW", "CW", "CCW"])
    bad = Airframe("x", (*quad.rotors[:3], Rotor((0.2, -0.2, 0), (0, 0, -1), "up", 3)))  # type: ignore[arg-type]
    with pytest.raises(AirframeError, match=r"^rotors\[3\]\.spin: expected CCW or CW"):
        bad.checked()
    with pytest.raises(AirframeError, match=r"^allow_uncontrolled\[0\]: expected one of Qx"):
        Airframe("x", quad.rotors, allow_uncontrolled=("Fx",)).checked()


FLYING_WING = """\
name: flying-wing
mass_kg: 1.2
battery_max_v: 12.6
propeller: {diameter_in: 8, ct: 0.1, cq: 0.005}
motor: {resistance_ohm: 0.1, kv_rpm_per_v: 1400, no_load_current_a: 0.5}
rotors:
  - {output: 2, position_m: [-0.3, 0, 0], axis: [1, 0, 0], spin: CW}
surfaces:
  - {name: elevon_l, output: 0, torque_per_unit: [-1.5, 1.0, 0]}
  - {name: elevon_r, output: 1, torque_per_unit: [1.5, 1.0, 0]}
"""


def test_allow_uncontrolled_yaw() -> None:
    with pytest.raises(AirframeError) as info:
        design_mixer(loads_airframe(FLYING_WING, "wing.yaml"))
    assert "no actuator controls Qz (yaw torque)" in str(info.value)
    assert str(info.value).endswith("add allow_uncontrolled: [Qz]")
    d = design_mixer(loads_airframe(FLYING_WING + "allow_uncontrolled: [Qz]\n", "wing.yaml"))
    assert d.controllability.uncontrolled == ("Fy", "Fz", "Qz")
    assert d.params["FIXED_WING"] == 0 and d.params["RC_F_AXIS"] == 0  # throttle on Fx
    # Every rotor spinning the same way couples yaw with thrust: no hint, since allowing yaw out
    # would not help (no force could be commanded on its own either).
    positions = [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]]
    with pytest.raises(AirframeError, match=r"\(Fz only moves together with Qz\)$"):
        design_mixer(Airframe.from_lists(positions, ["CCW"] * 4))
