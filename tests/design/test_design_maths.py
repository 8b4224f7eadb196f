"""The maths of a designed mixer: canned geometries give the canned matrices, conventions,
controllability, and the roscopter convenience script's matrix."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightmix.design import Airframe, Motor, Propeller, Rotor, Surface, design_mixer
from flightmix.firmware._canned import LAYOUTS
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._airframe import effectiveness

#: Canned id of each example laid out like a canned mixer.
CANNED_EXAMPLES = {"quad_plus": 1, "quad_x": 2, "hex_x": 4, "octo_x": 6, "y6": 7, "x8": 8}
TOL = 1e-3  # the tolerance; hex and Y6 differ by 2e-4 (the firmware's 0.1667, 0.866)


def _layout_airframe(mixer_id: int, arm_m: float) -> Airframe:
    """An airframe built from flightmix's table of canned layouts (reference section 9)."""
    positions, spins = [], []
    for r in LAYOUTS[mixer_id]:
        a = math.radians(r.angle_deg)
        z = 0.0 if r.coaxial_upper is None else (-0.05 if r.coaxial_upper else 0.05)
        positions.append([arm_m * math.cos(a), arm_m * math.sin(a), z])
        spins.append(r.spin)
    return Airframe.from_lists(
        positions,
        spins,
        propeller=Propeller(0.3, 0.09, 0.006),
        motor=Motor.from_rpm_per_volt(0.1, 700, 0.6),
        battery_max_v=22.2,
        mass_kg=3.0,
    )


@pytest.mark.parametrize("mixer_id", sorted(LAYOUTS))
@pytest.mark.parametrize("arm_m", [0.18, 0.6])
def test_normalised_canned_layout_gives_canned_matrix(
    firmware_canned: dict[int, dict[str, Any]], mixer_id: int, arm_m: float
) -> None:
    d = design_mixer(_layout_airframe(mixer_id, arm_m), normalised=True)
    want = np.array(firmware_canned[mixer_id]["primary"], dtype=np.float64)
    err = np.abs(d.table.matrix.astype(np.float64) - want).max()
    assert err < TOL, f"mixer {mixer_id}: max |diff| {err:g}"
    assert d.params["USE_MOTOR_PARAM"] == 0


@pytest.mark.parametrize("name", sorted(CANNED_EXAMPLES))
def test_canned_examples_give_canned_matrix_and_header(
    firmware_canned: dict[int, dict[str, Any]], airframes_dir: Path, name: str
) -> None:
    fw = firmware_canned[CANNED_EXAMPLES[name]]
    d = design_mixer(load_airframe(airframes_dir / f"{name}.yaml"), normalised=True)
    want = np.array(fw["primary"], dtype=np.float64)
    assert np.abs(d.table.matrix.astype(np.float64) - want).max() < TOL
    assert [t.short for t in d.table.output_types] == fw["output_type"]
    assert list(d.table.pwm_rate_hz) == [float(r) for r in fw["pwm_rate"]]
    # The effectiveness table itself is the canned one (stored, rows Fz..Qz), to the firmware's
    # 4-digit roundings.
    stored = np.array(fw["canned"], dtype=np.float64)[:6, : d.normalised_effectiveness.shape[1]]
    assert np.abs(d.normalised_effectiveness - stored).max() < 2e-4


def test_spin_convention_matches_the_canned_tables(
    firmware_canned: dict[int, dict[str, Any]], airframes_dir: Path
) -> None:
    # CCW seen from above -> +Qz, as the canned tables; also in physical units.
    af = load_airframe(airframes_dir / "quad_x.yaml")
    qz = effectiveness(af)[5]
    stored = np.array(firmware_canned[2]["canned"])[5, :4]
    assert np.array_equal(np.sign(qz), np.sign(stored))
    assert [r.spin for r in af.rotors] == ["CCW", "CW", "CCW", "CW"]
    assert qz[0] > 0


@pytest.mark.parametrize(("name", "canned_id"), [("fixedwing_aetr", 9), ("vtail", 10)])
def test_normalised_fixed_wings_give_canned_matrix(
    firmware_canned: dict[int, dict[str, Any]], airframes_dir: Path, name: str, canned_id: int
) -> None:
    d = design_mixer(load_airframe(airframes_dir / f"{name}.yaml"), normalised=True)
    got = d.table.matrix.astype(np.float64)
    want = np.array(firmware_canned[canned_id]["primary"], dtype=np.float64)
    # One entry differs: Fx -> aileron trims the propeller's drag torque (roll), which the canned
    # tables ignore. Everything else is the canned matrix.
    trim = got[0, 0]
    got[0, 0] = want[0, 0]
    assert np.abs(got - want).max() < TOL
    spin = d.airframe.rotors[0].spin_sign  # drag torque on the vehicle is -s kQ e, e = +x
    assert 0.0 < abs(trim) < 0.2 and np.sign(trim) == spin
    assert d.params["FIXED_WING"] == 1 and d.params["RC_F_AXIS"] == 0
    assert [t.short for t in d.table.output_types] == firmware_canned[canned_id]["output_type"]


def test_flat_multirotor_reports_it_cannot_push_sideways(airframes_dir: Path) -> None:
    d = design_mixer(load_airframe(airframes_dir / "hex_x.yaml"))
    c = d.controllability
    assert c.rank == 4
    assert c.controlled == ("Fz", "Qx", "Qy", "Qz")
    assert c.uncontrolled == ("Fx", "Fy") and c.coupled == ()
    assert np.all(d.table.matrix[0:2] == 0)
    text = d.report.text()
    assert "not controlled: Fx (forward force), Fy (sideways force)" in text
    assert d.report.to_dict()["controllability"]["uncontrolled"] == ["Fx", "Fy"]


def test_tilted_hex_controls_every_axis(airframes_dir: Path) -> None:
    d = design_mixer(load_airframe(airframes_dir / "hex_tilted.yaml"))
    c = d.controllability
    assert c.rank == 6 and c.controlled == ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz")
    assert math.isfinite(c.condition_number) and c.condition_number < 100
    # Effectiveness times mixer is the identity (all six axes controlled).
    assert np.allclose(d.effectiveness @ d.mixer, np.eye(6), atol=1e-9)


@pytest.mark.parametrize("normalised", [False, True])
@pytest.mark.parametrize("name", ["quad_x", "octo_x", "y6", "hex_tilted", "quadplane", "vtail"])
def test_effectiveness_times_mixer_is_identity_on_controlled_axes(
    airframes_dir: Path, name: str, normalised: bool
) -> None:
    d = design_mixer(load_airframe(airframes_dir / f"{name}.yaml"), normalised=normalised)
    idx = [("Fx", "Fy", "Fz", "Qx", "Qy", "Qz").index(a) for a in d.controllability.controlled]
    b = d.normalised_effectiveness if normalised else d.effectiveness
    product = b @ d.mixer
    assert np.allclose(product[:, idx], np.eye(6)[:, idx], atol=1e-9 * np.abs(product).max())
    assert d.controllability.identity_error < 1e-9


def _script_matrix(cfg: dict[str, Any]) -> np.ndarray:
    """The convenience script's maths (reference section 10), written out independently:
    F = C_T rho D^4 / (4 pi^2) e, Q = r x F + C_Q rho D^5 / (4 pi^2) d e, mixer = pinv."""
    n = cfg["num_motors"]
    m = np.zeros((6, n))
    kt = cfg["prop_ct"] * cfg["air_density"] * cfg["prop_diameter"] ** 4 / (4 * np.pi**2)
    kq = cfg["prop_cq"] * cfg["air_density"] * cfg["prop_diameter"] ** 5 / (4 * np.pi**2)
    for i in range(n):
        e = np.array(cfg["motor_orientations"][i], dtype=float)
        f = kt * e
        m[:3, i] = f
        m[3:, i] = np.cross(np.array(cfg["motor_positions"][i], dtype=float), f) + (
            kq * cfg["motor_directions"][i] * e
        )
    return np.linalg.pinv(m)  # (n, 6): output x input


def _yaml(path: Path) -> dict[str, Any]:
    import yaml

    data: dict[str, Any] = yaml.safe_load(path.read_text())
    return data


def test_roscopter_example_reproduces_the_script(airframes_dir: Path) -> None:
    path = airframes_dir / "roscopter_multirotor_frame_config.yaml"
    d = design_mixer(load_airframe(path))
    script = _script_matrix(_yaml(path))
    got = d.table.matrix[:6, :4].astype(np.float64).T
    assert np.allclose(got, script, rtol=1e-6, atol=1e-6 * np.abs(script).max())
    # The figures this configuration gives (documented in the example file).
    assert got[:, 2] == pytest.approx([-5098.03] * 4, abs=0.01)
    assert np.abs(got[:, 3:5]) == pytest.approx(np.full((4, 2), 22184.64), abs=0.01)
    # float32 storage: one unit in the last place of 223011 is 0.016.
    assert np.abs(got[:, 5]) == pytest.approx([223010.99] * 4, abs=0.05)
    assert d.params["USE_MOTOR_PARAM"] == 1 and d.params["PRIMARY_MIXER"] == 11


def test_roscopter_published_matrix(design_data: Path) -> None:
    # The figures: Fz -5814.79, Qx/Qy +-25303.71, Qz +-267065.89 (rosflight_sim's
    # multirotor_mixing_matrix_params.yaml). See the fixture for where its values come from.
    path = design_data / "roscopter_frame_config_sim.yaml"
    d = design_mixer(load_airframe(path))
    got = d.table.matrix[:6, :4].astype(np.float64).T
    assert got[:, 2] == pytest.approx([-5814.79] * 4, abs=0.01)
    assert got[:, 3] == pytest.approx([-25303.71, -25303.71, 25303.71, 25303.71], abs=0.01)
    assert got[:, 4] == pytest.approx([25303.71, -25303.71, -25303.71, 25303.71], abs=0.01)
    # float32: one unit in the last place of 267066 is 0.031.
    assert got[:, 5] == pytest.approx([267065.89, -267065.89, 267065.89, -267065.89], abs=0.07)
    assert np.allclose(got, _script_matrix(_yaml(path)), rtol=1e-6, atol=1e-3)


def test_asymmetric_tilted_config_matches_the_script() -> None:
    # Not only the symmetric case: an off-centre, tilted, 6-motor frame.
    rng = np.random.default_rng(7)
    cfg: dict[str, Any] = {
        "num_motors": 6,
        "motor_positions": (rng.uniform(-0.4, 0.4, (6, 3)) * [1, 1, 0.2]).tolist(),
        "motor_orientations": [],
        "motor_directions": [-1, 1, -1, 1, -1, 1],
        "prop_ct": 0.08,
        "prop_cq": 0.005,
        "prop_diameter": 0.3,
        "air_density": 1.1,
    }
    for _ in range(6):
        e = np.array([0.0, 0.0, -1.0]) + rng.uniform(-0.25, 0.25, 3)
        cfg["motor_orientations"].append((e / np.linalg.norm(e)).tolist())
    af = Airframe.from_lists(
        cfg["motor_positions"],
        ["CCW" if d == -1 else "CW" for d in cfg["motor_directions"]],
        axes=cfg["motor_orientations"],
        propeller=Propeller(0.3, 0.08, 0.005),
        air_density=1.1,
        battery_max_v=22.2,
        mass_kg=2.0,
    )
    d = design_mixer(af)
    script = _script_matrix(cfg)
    got = d.table.matrix[:6, :6].astype(np.float64).T
    assert np.allclose(got, script, rtol=2e-6, atol=2e-6 * np.abs(script).max())


def test_identical_rotors_give_plain_pinv() -> None:
    quad = Airframe.from_lists(
        [[0.25, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.25, 0], [0.2, -0.2, 0]],
        ["CCW", "CW", "CCW", "CW"],
        battery_max_v=22.2,
    )
    d = design_mixer(quad)
    want = np.linalg.pinv(d.effectiveness)
    assert np.allclose(d.mixer, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def test_weighted_inverse_shares_by_actuator_range() -> None:
    # A hexacopter with bigger propellers on the front pair: with more rotors than controlled
    # axes the inverse is not unique; the mixer is diag(s) pinv(B diag(s)), each rotor's command
    # weighted by its range (Omega_max^2), not plain pinv(B) of per-Omega^2 columns.
    big = Propeller(0.33, 0.1, 0.0065)
    angles = [30 + 60 * i for i in range(6)]
    base = Airframe.from_lists(
        [[0.3 * math.cos(math.radians(a)), 0.3 * math.sin(math.radians(a)), 0] for a in angles],
        ["CCW", "CW"] * 3,
        propeller=Propeller(0.254, 0.11, 0.0072),
        motor=Motor.from_rpm_per_volt(0.12, 920, 0.5),
        battery_max_v=16.8,
    )
    rotors = tuple(
        Rotor(r.position_m, r.axis, r.spin, r.output, propeller=big if i in (0, 5) else None)
        for i, r in enumerate(base.rotors)
    )
    d = design_mixer(Airframe("mixed", rotors, propeller=base.propeller, motor=base.motor,
                              battery_max_v=16.8))  # fmt: skip
    s = d.full_scale
    assert s[0] < s[1]  # the big propellers turn slower at full voltage
    want = s[:, None] * np.linalg.pinv(d.effectiveness * s[None, :])
    assert np.allclose(d.mixer, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    assert not np.allclose(d.mixer, np.linalg.pinv(d.effectiveness), rtol=1e-3)
    # Effectiveness times mixer is still the identity on the controlled axes.
    idx = [2, 3, 4, 5]
    product = d.effectiveness @ d.mixer
    assert np.allclose(product[:, idx], np.eye(6)[:, idx], atol=1e-9)
    # And the per-rotor propeller is flagged: the firmware's motor model is shared.
    assert any("its own motor or propeller" in w for w in d.warnings)


def test_servo_only_torque_axes_and_surfaces_columns(airframes_dir: Path) -> None:
    d = design_mixer(load_airframe(airframes_dir / "fixedwing_aetr.yaml"))
    m = d.table.matrix
    # Physical: deflection per N m on the servos: 1 / (torque at full deflection).
    assert m[3, 0] == pytest.approx(1 / 4.0) and m[4, 1] == pytest.approx(1 / 3.0)
    assert m[5, 2] == pytest.approx(1 / 1.5)
    assert d.controllability.controlled == ("Fx", "Qx", "Qy", "Qz")
    assert d.params["FIXED_WING"] == 0 and d.params["RC_F_AXIS"] == 0
    assert d.report.hover is None and "no vertical thrust" in (d.report.hover_note or "")


def test_surface_with_force() -> None:
    # A servo that gives a force (e.g. a vectoring vane) adds a force column.
    quad = Airframe.from_lists(
        [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]],
        ["CCW", "CW", "CCW", "CW"],
        surfaces=[Surface("vane", 5, torque_per_unit=(0, 0, 0.1), force_per_unit=(0, 2.0, 0))],
        battery_max_v=22.2,
    )
    d = design_mixer(quad)
    assert "Fy" in d.controllability.controlled
    assert d.table.matrix[1, 5] != 0 and d.table.output_types[5].label == "servo"
