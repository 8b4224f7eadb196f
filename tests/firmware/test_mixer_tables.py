"""The allocation seam: a Mixer built from tables, and saturation as a named step."""

from __future__ import annotations

import numpy as np
import pytest

from flightmix import Mixer, canned_mixer
from flightmix.alloc._saturation import FIRMWARE_SCALING, NO_SATURATION
from flightmix.design import design_mixer
from flightmix.firmware._canned import CANNED_NAMES, FIXED_WING_IDS
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._motor import RotorModel
from flightmix.plot._source import canned_params

RNG = np.random.default_rng(7)
COMMANDS = RNG.uniform(-1.5, 1.5, size=(2000, 6))


@pytest.mark.parametrize("name", CANNED_NAMES[1:])
def test_from_tables_mixes_as_the_parameter_set(name: str) -> None:
    params = canned_params(name)
    fixed = params.int_value("FIXED_WING") == 1
    board = Mixer(params)
    table = Mixer.from_tables(canned_mixer(name), fixed_wing=fixed, throttle_axis=0 if fixed else 2)
    assert table.output_types == board.output_types
    for override in (0, 3):
        want = board.mix_batch(COMMANDS, override=override)
        got = table.mix_batch(COMMANDS, override=override)
        assert np.array_equal(got.raw, want.raw) and np.array_equal(got.pwm_us, want.pwm_us)
        assert np.array_equal(got.max_output, want.max_output)


def test_from_tables_with_a_motor_model_is_the_designed_board() -> None:
    from pathlib import Path

    af = load_airframe(Path(__file__).resolve().parents[2] / "examples/airframes/hex_x.yaml")
    design = design_mixer(af)
    board = Mixer(design.params)
    model = RotorModel.from_params(design.params, 1.225)
    table = Mixer.from_tables(
        design.table,
        motor_model=model,
        battery_max_v=design.params.float_value("BATT_VOLT_MAX"),
    )
    commands = COMMANDS * np.array([2, 2, 40, 3, 3, 1])
    want = board.mix_batch(commands, battery_voltage=15.0)
    got = table.mix_batch(commands, battery_voltage=15.0)
    assert np.array_equal(got.raw, want.raw) and np.array_equal(got.max_output, want.max_output)
    assert table.uses_motor_model


def test_from_tables_secondary_is_used_without_override() -> None:
    mixer = Mixer.from_tables(canned_mixer("quad_x"), canned_mixer("quad_plus"))
    assert np.array_equal(mixer.applied_matrix("none"), canned_mixer("quad_plus").matrix)
    assert np.array_equal(mixer.applied_matrix("both"), canned_mixer("quad_x").matrix)


def test_the_firmware_saturation_step_is_the_kernels() -> None:
    table = canned_mixer("hex_x")
    mixer = Mixer.from_tables(table, spin_when_armed=False)
    u = COMMANDS.copy()
    u[:, 2] = -np.abs(u[:, 2]) - 0.2  # above the idle throttle: no yaw cut
    raw = mixer.mix_batch(u)
    # The mixer's outputs before saturation: float32 sums in the firmware's order.
    m = np.asarray(table.matrix, dtype=np.float32)
    u32 = u.astype(np.float32)
    pre = np.zeros((u.shape[0], 10), dtype=np.float32)
    for j in range(6):
        if np.any(m[j] != 0):
            pre = pre + u32[:, j : j + 1] * m[j]
    motors = np.array([t.label == "motor" for t in table.output_types])
    pre[:, ~motors] = 0
    scaled, peak = FIRMWARE_SCALING.saturate(pre, motors)
    assert np.array_equal(peak, raw.max_output)
    assert np.array_equal(np.clip(scaled[:, motors], 0, 1), raw.raw[:, :10][:, motors])
    assert (peak > 1).any() and (peak == 1).any()
    # The fixed-wing path does not scale.
    same, ones = FIRMWARE_SCALING.saturate(pre, motors, fixed_wing=True)
    assert np.array_equal(same, pre) and (ones == 1).all()
    # Another strategy beside it: inputs are left alone.
    before = pre.copy()
    out, div = NO_SATURATION.saturate(pre, motors)
    assert np.array_equal(out, pre) and np.array_equal(pre, before) and (div == 1).all()
    assert FIRMWARE_SCALING.name == "firmware" and NO_SATURATION.name == "none"


def test_fixed_wing_ids_are_the_tables() -> None:
    assert {CANNED_NAMES.index(n) for n in ("fixedwing", "vtail")} == set(FIXED_WING_IDS)
