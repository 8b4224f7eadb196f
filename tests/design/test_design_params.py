"""The parameter set a design writes: complete, float32-exact, merged without losing anything."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import flightmix
from flightmix.design import DesignError
from flightmix.params import load_params
from flightmix.params._schema import SCHEMA, to_float32

SAVED = Path(__file__).resolve().parents[1] / "data" / "example-saved-params-vtail.yaml"
MOTOR_PARAMS = [
    "NUM_MOTORS",
    "MOTOR_RESISTANCE",
    "MOTOR_KV",
    "NO_LOAD_CURRENT",
    "PROP_DIAMETER",
    "PROP_CT",
    "PROP_CQ",
    "BATT_VOLT_MAX",
]


GAIN_LOOPS = ("ROLL_ANG", "ROLL_RATE", "PITCH_ANG", "PITCH_RATE", "YAW_RATE")


def _expected_names(prefix: str) -> set[str]:
    names = {f"{prefix}_MIXER_{a}_{b}" for a in range(10) for b in range(10)}
    names |= {f"PRI_MIXER_OUT_{i}" for i in range(10)} | {f"PRI_MIXER_PWM_{i}" for i in range(10)}
    names |= set(MOTOR_PARAMS) | {
        "USE_MOTOR_PARAM",
        "SECONDARY_MIXER",
        "FIXED_WING",
        "RC_F_AXIS",
        "FAILSAFE_THR",
    }
    # the controller gains designed for the vehicle (flightmix.design._gains)
    names |= {f"PID_{loop}_{t}" for loop in GAIN_LOOPS for t in "PID"}
    if prefix == "PRI":
        names.add("PRIMARY_MIXER")
    return names


def test_primary_set_is_complete(airframes_dir: Path) -> None:
    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "hex_x.yaml"))
    p = d.params
    assert set(p) == _expected_names("PRI")
    assert p["PRIMARY_MIXER"] == 11 and p["SECONDARY_MIXER"] == 255
    assert p["USE_MOTOR_PARAM"] == 1 and p["NUM_MOTORS"] == 6
    assert p["FIXED_WING"] == 0 and p["RC_F_AXIS"] == 2
    for name in p:
        assert p.type_code(name) == SCHEMA[name].type_code
    # Unused rows and columns are written as zeros, so no stale value survives on the board.
    for a in range(10):
        for b in range(10):
            if a >= 6 or b >= 6:
                assert p[f"PRI_MIXER_{a}_{b}"] == 0.0
    assert [p[f"PRI_MIXER_OUT_{i}"] for i in range(10)] == [2] * 6 + [0] * 4
    assert all(p[f"PRI_MIXER_PWM_{i}"] > 0 for i in range(10))  # never 0 (STM32 divides by it)


def test_values_are_float32_of_what_was_designed(airframes_dir: Path) -> None:
    af = flightmix.load_airframe(airframes_dir / "octo_x.yaml")
    d = flightmix.design_mixer(af)
    p = d.params
    assert p["MOTOR_RESISTANCE"] == to_float32(af.motor.resistance_ohm)
    assert p["MOTOR_KV"] == to_float32(af.motor.kv_v_s_per_rad)  # converted from rpm/V
    assert p["MOTOR_KV"] == to_float32(60 / (2 * math.pi * 330))
    assert p["NO_LOAD_CURRENT"] == to_float32(af.motor.no_load_current_a)
    assert p["PROP_DIAMETER"] == to_float32(af.propeller.diameter_m)
    assert p["PROP_CT"] == to_float32(af.propeller.ct)
    assert p["PROP_CQ"] == to_float32(af.propeller.cq)
    assert p["BATT_VOLT_MAX"] == to_float32(af.battery_max_v)
    for j, r in enumerate(d.airframe.rotors):
        for a in range(6):
            assert p[f"PRI_MIXER_{a}_{r.output}"] == float(np.float32(d.mixer[j, a]))
    # Not rounded to 4 decimals (what the convenience script writes).
    entries = [p[f"PRI_MIXER_{a}_0"] for a in range(6) if p[f"PRI_MIXER_{a}_0"] != 0]
    assert any(round(x, 4) != x for x in entries)


def test_matrix_recomputed_from_the_written_parameters(airframes_dir: Path) -> None:
    # The written PROP_* values, with the airframe's geometry, give the written matrix: the
    # matrix was computed with exactly these values.
    af = flightmix.load_airframe(airframes_dir / "quad_plus.yaml")
    p = flightmix.design_mixer(af).params
    rho = af.air_density
    kt = p["PROP_CT"] * rho * p["PROP_DIAMETER"] ** 4 / (4 * math.pi**2)
    kq = p["PROP_CQ"] * rho * p["PROP_DIAMETER"] ** 5 / (4 * math.pi**2)
    b = np.zeros((6, 4))
    for j, r in enumerate(af.rotors):
        f = kt * np.array(r.axis)
        s = 1.0 if r.spin == "CCW" else -1.0
        b[:, j] = np.concatenate([f, np.cross(r.position_m, f) - s * kq * np.array(r.axis)])
    want = np.linalg.pinv(b)
    got = np.array([[p[f"PRI_MIXER_{a}_{j}"] for a in range(6)] for j in range(4)])
    assert np.allclose(got, want, rtol=1e-6, atol=1e-6 * np.abs(want).max())


def test_secondary_set(airframes_dir: Path) -> None:
    d = flightmix.design_mixer(
        flightmix.load_airframe(airframes_dir / "quad_x.yaml"), normalised=True, secondary=True
    )
    p = d.params
    assert set(p) == _expected_names("SEC")
    assert p["SECONDARY_MIXER"] == 11 and "PRIMARY_MIXER" not in p
    assert p["USE_MOTOR_PARAM"] == 0
    assert not any(n.startswith("PRI_MIXER_") and n[10].isdigit() for n in p)
    assert p["SEC_MIXER_2_0"] == pytest.approx(-1.0, abs=1e-6)
    assert any("secondary mixer" in w for w in d.warnings)


def test_merge_keeps_every_other_parameter(airframes_dir: Path) -> None:
    saved = load_params(SAVED)
    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "quad_x.yaml"))
    merged, warnings = d.merged_into(saved)
    assert set(merged) == set(saved)  # a whole board: the design adds no new names
    for name in saved:
        if name in d.params and name != "SECONDARY_MIXER":
            assert merged[name] == d.params[name], name
        else:
            assert merged[name] == saved[name], name
    assert merged["PRIMARY_MIXER"] == 11 and merged["FIXED_WING"] == 0
    assert merged["RC_F_AXIS"] == 2  # the saved fixed wing had 0
    # the saved SECONDARY_MIXER is 255; the saved fixed wing's FAILSAFE_THR = 0 would drop this
    # quad on RC loss, so the design's own is written, and said
    assert saved.float_value("FAILSAFE_THR") == 0.0
    (w,) = warnings
    assert "FAILSAFE_THR = 0 is under half" in w and "on RC loss it would fall" in w


def test_merge_keeps_a_valid_saved_failsafe_throttle(airframes_dir: Path) -> None:
    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "quad_x.yaml"))
    hover_stick = d.params.float_value("FAILSAFE_THR") / 0.9
    for kept in (0.6 * hover_stick, 0.95):  # a user's own choice above half the hover: kept
        merged, warnings = d.merged_into(load_params(SAVED).updated({"FAILSAFE_THR": kept}))
        assert merged.float_value("FAILSAFE_THR") == pytest.approx(kept, abs=1e-6)
        assert warnings == ()


def test_merge_replaces_a_canned_secondary_under_a_physical_design(airframes_dir: Path) -> None:
    # USE_MOTOR_PARAM = 1 applies to both mixers: a canned secondary's throttle-sized rows would
    # be read as Omega^2 whenever offboard control is active, and the vehicle drops.
    saved = load_params(SAVED).updated({"SECONDARY_MIXER": 2, "FAILSAFE_THR": 0.45})
    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "quad_x.yaml"))
    merged, warnings = d.merged_into(saved)
    assert merged["SECONDARY_MIXER"] == 255 and merged["USE_MOTOR_PARAM"] == 1
    assert len(warnings) == 1 and "SECONDARY_MIXER = 2 (quad_x) is replaced by" in warnings[0]
    assert "throttle units" in warnings[0] and "Omega^2" in warnings[0]


def test_merge_keeps_a_canned_secondary_under_a_normalised_design(airframes_dir: Path) -> None:
    saved = load_params(SAVED).updated({"SECONDARY_MIXER": 2, "FAILSAFE_THR": 0.45})
    quad = flightmix.load_airframe(airframes_dir / "quad_x.yaml")
    merged, warnings = flightmix.design_mixer(quad, normalised=True).merged_into(saved)
    assert merged["SECONDARY_MIXER"] == 2
    assert len(warnings) == 1 and "SECONDARY_MIXER = 2 is kept" in warnings[0]


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_merge_keeps_a_custom_secondary_only_in_the_design_s_units(
    airframes_dir: Path, normalised: bool
) -> None:
    quad = flightmix.load_airframe(airframes_dir / "quad_x.yaml")
    design = flightmix.design_mixer(quad, normalised=normalised)
    for sec_normalised, kept in ((normalised, True), (not normalised, False)):
        board = flightmix.design_mixer(quad, normalised=sec_normalised, secondary=True).params
        merged, warnings = design.merged_into(board.updated({"FAILSAFE_THR": 0.3}))
        assert merged["SECONDARY_MIXER"] == (11 if kept else 255), sec_normalised
        assert merged["USE_MOTOR_PARAM"] == (0 if normalised else 1)
        (said,) = warnings
        assert ("= 11 is kept" in said) == kept, said
        assert ("= 11 is replaced by SECONDARY_MIXER = 255" in said) == (not kept), said


@pytest.mark.parametrize("normalised", [False, True], ids=["physical", "normalised"])
def test_secondary_over_a_custom_primary_of_the_other_units_is_an_error(
    airframes_dir: Path, normalised: bool
) -> None:
    # The secondary's USE_MOTOR_PARAM applies to the saved custom primary too: a normalised
    # primary read as Omega^2 barely turns the motors, a physical one read as throttle saturates.
    hexa = flightmix.load_airframe(airframes_dir / "hex_x.yaml")
    quad = flightmix.load_airframe(airframes_dir / "quad_x.yaml")
    primary = flightmix.design_mixer(hexa, normalised=not normalised).params
    with pytest.raises(DesignError, match=r"PRIMARY_MIXER is 11: the saved custom primary"):
        flightmix.design_mixer(quad, normalised=normalised, secondary=True).merged_into(primary)
    same = flightmix.design_mixer(hexa, normalised=normalised).params
    merged, _ = flightmix.design_mixer(quad, normalised=normalised, secondary=True).merged_into(
        same
    )
    assert merged["PRIMARY_MIXER"] == 11 and merged["SECONDARY_MIXER"] == 11


def test_merge_into_an_empty_set_warns(airframes_dir: Path, tmp_path: Path) -> None:
    empty = tmp_path / "empty.yaml"
    empty.write_text("[]\n", encoding="utf-8")  # a list of no parameters (an empty file is refused)
    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "quad_x.yaml"))
    merged, warnings = d.merged_into(load_params(empty))
    assert merged == d.params
    assert any(w.startswith(f"{empty}: holds no saved parameters") for w in warnings), warnings


def test_secondary_against_canned_primary(airframes_dir: Path) -> None:
    board = flightmix.ParamSet.from_mapping({"PRIMARY_MIXER": 2})
    quad = flightmix.load_airframe(airframes_dir / "quad_x.yaml")
    with pytest.raises(
        DesignError,
        match=r"PRIMARY_MIXER is 2 \(quad_x\), a canned mixer.*never loads the motor constants",
    ):
        flightmix.design_mixer(quad, secondary=True).merged_into(board)
    hexa = flightmix.load_airframe(airframes_dir / "hex_x.yaml")
    with pytest.raises(DesignError, match=r"makes out4 aux, but the secondary drives it as motor"):
        flightmix.design_mixer(hexa, normalised=True, secondary=True).merged_into(board)
    merged, _ = flightmix.design_mixer(quad, normalised=True, secondary=True).merged_into(board)
    assert "PRI_MIXER_OUT_0" not in merged  # the firmware writes the canned header itself


def test_secondary_against_custom_primary_warns_on_header_change(airframes_dir: Path) -> None:
    primary = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "hex_x.yaml"))
    quad = flightmix.load_airframe(airframes_dir / "quad_x.yaml")
    _, warnings = flightmix.design_mixer(quad, secondary=True).merged_into(primary.params)
    assert any("header of the custom primary changes" in w for w in warnings)


def test_normalised_and_physical_share_one_geometry(airframes_dir: Path) -> None:
    # physical = diag(s) normalised diag(1/U): the two forms are the same mixer in two units.
    af = flightmix.load_airframe(airframes_dir / "hex_tilted.yaml")
    phys = flightmix.design_mixer(af)
    norm = flightmix.design_mixer(af, normalised=True)
    want = phys.full_scale[:, None] * norm.mixer / norm.units[None, :]
    assert np.allclose(phys.mixer, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())


def test_merge_writes_a_valid_failsafe_throttle(airframes_dir: Path) -> None:
    # FAILSAFE_THR defaults to -1: a multirotor board refuses to arm until it is set in 0..1, so
    # the design writes DEFAULT_FAILSAFE_THROTTLE unless the saved set holds a valid one.
    from flightmix.firmware._selection import DEFAULT_FAILSAFE_THROTTLE

    d = flightmix.design_mixer(flightmix.load_airframe(airframes_dir / "quad_x.yaml"))
    board = flightmix.ParamSet.from_mapping({"RC_ARM_THRESHOLD": 0.2})
    merged, warnings = d.merged_into(board)
    assert merged["RC_ARM_THRESHOLD"] == board["RC_ARM_THRESHOLD"]
    # the design's own, 0.9 x the hover stick throttle (not the fallback default)
    designed = d.params.float_value("FAILSAFE_THR")
    assert 0.0 < designed < 1.0 and designed != pytest.approx(DEFAULT_FAILSAFE_THROTTLE)
    assert merged["FAILSAFE_THR"] == pytest.approx(designed)
    assert not any("will not arm" in w for w in warnings)
    bad = flightmix.ParamSet.from_mapping({"FAILSAFE_THR": -1.0})
    merged, _ = d.merged_into(bad)
    assert merged["FAILSAFE_THR"] == pytest.approx(designed)
