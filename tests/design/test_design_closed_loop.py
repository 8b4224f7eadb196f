"""Closing the loop: design -> parameters -> flightmix.Mixer -> an independent motor model.

The motor model and the wrench here are written out from the reference (sections 4 and 10),
not taken from flightmix.design, so that a wrong sign or unit in the design shows up.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import flightmix
from flightmix.design import Airframe
from flightmix.params import load_params, save_params

G = 9.80665
#: Rotor-only airframes whose rotors all use the shared motor and propeller.
MULTIROTORS = [
    "quad_x",
    "quad_plus",
    "hex_x",
    "octo_x",
    "y6",
    "x8",
    "hex_tilted",
    "roscopter_multirotor_frame_config",
]


def _omega(params: flightmix.ParamSet, throttle: float, battery: float, rho: float) -> float:
    """Section 4 backwards: the rotor speed at which V_in = throttle * battery."""
    r = params.float_value("MOTOR_RESISTANCE")
    kv = params.float_value("MOTOR_KV")
    i0 = params.float_value("NO_LOAD_CURRENT")
    d = params.float_value("PROP_DIAMETER")
    cq = params.float_value("PROP_CQ")
    a = rho * d**5 * cq * r / (4 * math.pi**2 * kv)
    c = r * i0 - throttle * battery
    return (-kv + math.sqrt(kv * kv - 4 * a * c)) / (2 * a)


def _wrench(
    af: Airframe, params: flightmix.ParamSet, raw: np.ndarray, battery: float
) -> np.ndarray:
    """Section 10: F = C_T rho D^4 Omega^2 / (4 pi^2) e and
    Q = r x F - s C_Q rho D^5 Omega^2 / (4 pi^2) e (s = +1 CCW from above), plus each servo's
    torque and force times its deflection."""
    rho = af.air_density
    d = params.float_value("PROP_DIAMETER")
    ct = params.float_value("PROP_CT")
    cq = params.float_value("PROP_CQ")
    w = np.zeros(6)
    for rotor in af.rotors:
        om2 = _omega(params, float(raw[rotor.output]), battery, rho) ** 2
        e = np.array(rotor.axis)
        f = ct * rho * d**4 / (4 * math.pi**2) * om2 * e
        s = 1.0 if rotor.spin == "CCW" else -1.0
        q = (
            np.cross(np.array(rotor.position_m), f)
            - s * cq * rho * d**5 / (4 * math.pi**2) * om2 * e
        )
        w += np.concatenate([f, q])
    for surface in af.surfaces:
        deflection = 2.0 * float(raw[surface.output]) - 1.0
        w += deflection * np.concatenate([surface.force_per_unit, surface.torque_per_unit])
    return w


def _mix(params: flightmix.ParamSet, u: list[float], battery: float, rho: float) -> np.ndarray:
    out = flightmix.Mixer(params).mix(u, battery_voltage=battery, rho=rho)
    assert not out.errors, out.errors
    return np.asarray(out.raw, dtype=np.float64)


@pytest.mark.parametrize("name", [*MULTIROTORS, "quadplane"])
def test_hover_thrust_holds_the_weight(airframes_dir: Path, name: str) -> None:
    af = flightmix.load_airframe(airframes_dir / f"{name}.yaml")
    design = flightmix.design_mixer(af)
    params = design.params
    m = af.mass_kg
    battery = params.float_value("BATT_VOLT_MAX")
    raw = _mix(params, [0, 0, -m * G, 0, 0, 0], battery, af.air_density)
    w = _wrench(design.airframe, params, raw, battery)
    assert -w[2] == pytest.approx(m * G, rel=0.01)
    # Each lifting motor is inside (idle, 1): a real hover, not a clamp.
    lifting = [r.output for r in af.rotors if r.axis[2] < -0.5]
    assert all(0.1 < raw[o] < 1.0 for o in lifting), raw
    # The report's hover is the same mix.
    hover = design.report.hover
    assert hover is not None and hover.feasible
    assert hover.raw[: len(lifting)] == pytest.approx([raw[o] for o in lifting[: len(lifting)]])


@pytest.mark.parametrize("name", [*MULTIROTORS, "quadplane"])
@pytest.mark.parametrize("axis", [3, 4, 5], ids=["roll", "pitch", "yaw"])
@pytest.mark.parametrize("sign", [1, -1], ids=["pos", "neg"])
def test_pure_torque_gives_that_torque_and_nothing_else(
    airframes_dir: Path, name: str, axis: int, sign: int
) -> None:
    af = flightmix.load_airframe(airframes_dir / f"{name}.yaml")
    design = flightmix.design_mixer(af)
    params = design.params
    battery = params.float_value("BATT_VOLT_MAX")
    tau = 0.5 * sign * float(design.authority.axis_limits[axis - 3].min())
    assert abs(tau) > 0.01
    hover = [0.0, 0.0, -af.mass_kg * G, 0.0, 0.0, 0.0]
    command = list(hover)
    command[axis] = tau
    base = _wrench(design.airframe, params, _mix(params, hover, battery, af.air_density), battery)
    got = _wrench(design.airframe, params, _mix(params, command, battery, af.air_density), battery)
    delta = got - base
    assert delta[axis] == pytest.approx(tau, rel=0.01)
    others = [k for k in (3, 4, 5) if k != axis]
    assert np.all(np.abs(delta[others]) < 0.01 * abs(tau)), delta
    assert np.all(np.abs(delta[:3]) < 1e-3 * af.mass_kg * G), delta


def test_saved_file_mixes_the_same(airframes_dir: Path, tmp_path: Path) -> None:
    design = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "octo_x.yaml"))
    path = tmp_path / "octo.yaml"
    save_params(design.params, path)
    loaded = load_params(path)
    assert loaded == design.params
    rng = np.random.default_rng(3)
    commands = np.column_stack(
        [np.zeros(50), np.zeros(50), rng.uniform(-120, -20, 50), rng.uniform(-5, 5, (50, 3))]
    )
    a = flightmix.Mixer(design.params).mix_batch(commands)
    b = flightmix.Mixer(loaded).mix_batch(commands)
    assert np.array_equal(a.raw, b.raw)


def test_normalised_design_hovers_through_the_search(airframes_dir: Path) -> None:
    af = flightmix.load_airframe(airframes_dir / "hex_x.yaml")
    design = flightmix.design_mixer(af, normalised=True)
    hover = design.report.hover
    assert hover is not None
    raw = _mix(design.params, list(hover.command), af.battery_max_v, af.air_density)
    w = _wrench(design.airframe, design.params, raw, af.battery_max_v)
    assert -w[2] == pytest.approx(af.mass_kg * G, rel=0.01)
    assert -1.0 < hover.command[2] < 0.0  # canned units: Fz in [-1, 0]


def test_secondary_merged_over_a_canned_primary(airframes_dir: Path) -> None:
    # A normalised quad X designed as the secondary, beside the canned quad X as primary: with
    # no RC override the firmware mixes with the secondary's rows, which match the canned ones.
    board = flightmix.ParamSet.from_mapping({"PRIMARY_MIXER": 2, "MOTOR_IDLE_THR": 0.05})
    design = flightmix.design_mixer(
        flightmix.load_airframe(airframes_dir / "quad_x.yaml"), normalised=True, secondary=True
    )
    merged, _ = design.merged_into(board)
    assert merged["SECONDARY_MIXER"] == 11 and merged["PRIMARY_MIXER"] == 2
    assert merged["MOTOR_IDLE_THR"] == board["MOTOR_IDLE_THR"]
    mixer = flightmix.Mixer(merged)
    for u in ([0, 0, -0.5, 0.1, -0.05, 0.02], [0, 0, -0.3, -0.1, 0.1, -0.05]):
        ours = mixer.mix(u, override="none").raw  # secondary rows
        canned = mixer.mix(u, override="both").raw  # primary rows
        assert np.allclose(ours, canned, atol=1e-3)
        assert not np.array_equal(mixer.applied_matrix("none"), mixer.applied_matrix("both"))
