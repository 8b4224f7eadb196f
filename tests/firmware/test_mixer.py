"""The firmware-equivalent mixer against the cases printed by the real firmware, and its contract.

Reference: docs/firmware/mixer.md, sections 1-4 and 11. Every expected number from the firmware is
loaded from tests/data (see conftest.py); the other expectations follow from the contract.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import flightmix
from flightmix import (
    FlightmixError,
    Mixer,
    MixerError,
    MixerTable,
    ParamError,
    ParamSet,
    canned_mixer,
    jit,
)

RAW_TOL = 1e-5
PWM_TOL = 0  # the firmware's pulse widths exactly (issue 21: its own float32 inversion)
N_CHANNELS = 14

#: Section 3, override bits by meaning (not the masks under test).
ATTITUDE_BITS = (0x1, 0x4, 0x8, 0x10, 0x40, 0x80, 0x100)
THROTTLE_BITS = (0x2, 0x20, 0x200)


def _mix_case(mixer: Mixer, case) -> flightmix.MixOutput:
    return mixer.mix(case.u, override=case.override, armed=case.armed, **case.config.mix_kwargs())


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def _pwm(raw: np.ndarray) -> np.ndarray:
    """STM32 pulse width, computed here independently: trunc(float32(clip(raw)*1000 + 1000))."""
    c = np.clip(np.asarray(raw, dtype=np.float32), np.float32(0), np.float32(1))
    return (c * np.float32(1000) + np.float32(1000)).astype(np.int32)


# -- the firmware's own examples ------------------------------------------------------------------


def test_every_case_matches_the_firmware(example_case):
    mixer = Mixer(example_case.config.params)
    out = _mix_case(mixer, example_case)
    want_raw = np.array(example_case.raw, dtype=np.float64)
    want_pwm = np.array(example_case.pwm_us, dtype=np.int64)
    assert out.raw.shape == (N_CHANNELS,) and out.raw.dtype == np.float32
    assert out.pwm_us.shape == (N_CHANNELS,) and out.pwm_us.dtype == np.int32
    assert len(out.types) == N_CHANNELS
    raw_err = np.abs(out.raw.astype(np.float64) - want_raw)
    assert raw_err.max() <= RAW_TOL, (
        f"raw off by {raw_err.max():g} on channels {np.nonzero(raw_err > RAW_TOL)[0].tolist()}: "
        f"got {out.raw.tolist()}, firmware {example_case.raw}"
    )
    pwm_err = np.abs(out.pwm_us.astype(np.int64) - want_pwm)
    assert pwm_err.max() <= PWM_TOL, f"got {out.pwm_us.tolist()}, firmware {example_case.pwm_us}"
    # The pulse width is the truncated float32 of the raw value, as on the board.
    assert np.array_equal(out.pwm_us, _pwm(out.raw))


def test_every_pulse_width_is_exact(example_cases, pwm_stats):
    # With the firmware's own float32 inversion of the canned tables (issue 21), every pulse width
    # of every case is the firmware's, bit for bit: no 1 us slack.
    mixers: dict[int, Mixer] = {}
    exact_values = values = exact_cases = 0
    misses = []
    for case in example_cases:
        mixer = mixers.setdefault(case.config.line, Mixer(case.config.params))
        out = _mix_case(mixer, case)
        want = np.array(case.pwm_us)
        same = out.pwm_us == want
        exact_values += int(same.sum())
        values += same.size
        exact_cases += bool(same.all())
        for ch in np.nonzero(~same)[0]:
            misses.append((case.id, int(ch), int(out.pwm_us[ch]), int(want[ch])))
    pwm_stats.update(
        exact_values=exact_values, values=values, exact_cases=exact_cases, cases=len(example_cases)
    )
    assert len(example_cases) == 318
    assert values == 318 * N_CHANNELS
    assert misses == [], f"{len(misses)} of {values} pulse widths differ: {misses[:10]}"
    assert exact_cases == len(example_cases)


def test_pulse_widths_need_the_firmware_inversion(example_cases, monkeypatch):
    # The "no" on a real broken set-up: with the canned matrices rounded from a float64
    # pseudo-inverse (what flightmix did before), some pulse widths are 1 us off.
    from flightmix.firmware import _canned as canned
    from flightmix.firmware._tables import firmware_pinv

    canned._canned.cache_clear()
    monkeypatch.setattr(canned, "_inverted", lambda i: firmware_pinv(canned.stored_table(i)))
    try:
        misses = 0
        mixers: dict[int, Mixer] = {}
        for case in example_cases:
            mixer = mixers.setdefault(case.config.line, Mixer(case.config.params))
            misses += int((_mix_case(mixer, case).pwm_us != np.array(case.pwm_us)).sum())
    finally:
        monkeypatch.undo()
        canned._canned.cache_clear()
    assert misses > 0


def test_every_configuration_as_a_batch(example_config):
    cfg = example_config
    mixer = Mixer(cfg.params)
    u = np.array([c["u"] for c in cfg.cases], dtype=np.float64)
    override = np.array([c["override"] for c in cfg.cases], dtype=np.int64)
    armed = np.array([c["armed"] for c in cfg.cases], dtype=bool)
    batch = mixer.mix_batch(u, override=override, armed=armed, **cfg.mix_kwargs())
    n = len(cfg.cases)
    assert batch.raw.shape == (n, N_CHANNELS) and batch.raw.dtype == np.float32
    assert batch.pwm_us.shape == (n, N_CHANNELS) and batch.pwm_us.dtype == np.int32
    assert batch.max_output.shape == (n,)
    want_raw = np.array([c["raw"] for c in cfg.cases], dtype=np.float64)
    want_pwm = np.array([c["pwm_us"] for c in cfg.cases], dtype=np.int64)
    assert np.abs(batch.raw - want_raw).max() <= RAW_TOL
    assert np.abs(batch.pwm_us - want_pwm).max() <= PWM_TOL
    for i, c in enumerate(cfg.cases):
        single = mixer.mix(c["u"], override=c["override"], armed=c["armed"], **cfg.mix_kwargs())
        assert np.array_equal(_bits(batch.raw[i]), _bits(single.raw)), f"row {i}"
        assert np.array_equal(batch.pwm_us[i], single.pwm_us), f"row {i}"
        assert np.float32(single.max_output) == batch.max_output[i]
        assert batch.types == single.types


# -- the user guide's saturation example ----------------------------------------------------------


def test_guide_saturation_example():
    """Full throttle plus full roll on a quad X: two motors at 2000 us, two at 1333 us."""
    mixer = Mixer({"PRIMARY_MIXER": 2})
    m = mixer.applied_matrix()
    # The roll that moves the unscaled motor commands from 1 to 1.5 and 0.5.
    qx = 0.5 / abs(float(m[3, 0]))
    u = [0.0, 0.0, -1.0, qx, 0.0, 0.0]
    unscaled = np.array(u, dtype=np.float64) @ m[:6, :4].astype(np.float64)
    np.testing.assert_allclose(sorted(unscaled), [0.5, 0.5, 1.5, 1.5], atol=1e-6)
    out = mixer.mix(u)
    assert sorted(out.pwm_us[:4].tolist()) == [1333, 1333, 2000, 2000]
    assert out.max_output == pytest.approx(1.5, abs=1e-6)
    np.testing.assert_allclose(sorted(out.raw[:4]), [1 / 3, 1 / 3, 1, 1], atol=1e-6)
    # The motors that would have gone to 2500 us are the ones at 2000 us.
    assert np.array_equal(out.pwm_us[:4] == 2000, unscaled > 1)
    assert out.warnings == ()  # 1.5 is not above 2
    # Without the roll, full throttle puts every motor at full command (2000 us in the guide); the
    # firmware's own float32 inverse has Fz entries a few ulps from -1 (one at -1.0000001), so
    # the others are scaled by that and truncate to 1999 us, as on the board.
    flat = mixer.mix([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])
    assert flat.pwm_us[:4].max() == 2000 and flat.pwm_us[:4].min() >= 1999
    assert flat.max_output == pytest.approx(1.0, abs=1e-6)


def test_negative_motor_command_also_scales():
    # Quirk 2: saturation uses |value|.
    mixer = Mixer({"PRIMARY_MIXER": 2, "MOTOR_IDLE_THR": 0.0})
    m = mixer.applied_matrix()
    qx = 3.0 / abs(float(m[3, 0]))  # motors at -2.5 and +3.5 with Fz = -0.5
    out = mixer.mix([0, 0, -0.5, qx, 0, 0])
    assert out.max_output == pytest.approx(3.5, rel=1e-6)
    np.testing.assert_allclose(sorted(out.raw[:4]), [0, 0, 1, 1], atol=1e-6)
    # Motors at -2 and +1: the +1 motors shrink to 0.5 because of the negative ones.
    q = 1.5 / abs(float(m[3, 0]))
    out2 = mixer.mix([0, 0, 0.5, q, 0, 0])
    assert out2.max_output == pytest.approx(2.0, rel=1e-6)
    np.testing.assert_allclose(sorted(out2.raw[:4]), [0, 0, 0.5, 0.5], atol=1e-6)
    # Motors at 0.1 and 0.9: no scaling.
    out3 = mixer.mix([0, 0, -0.5, 0.4 / abs(float(m[3, 0])), 0, 0])
    assert out3.max_output == 1.0
    np.testing.assert_allclose(sorted(out3.raw[:4]), [0.1, 0.1, 0.9, 0.9], atol=1e-6)


# -- initialisation: primary, secondary, warnings and errors --------------------------------------


@pytest.mark.parametrize("primary", [255, 12, 13, 1000])
def test_invalid_primary_disables_mixing(primary):
    mixer = Mixer({"PRIMARY_MIXER": primary, "SECONDARY_MIXER": 2})
    assert mixer.mixing_enabled is False
    assert mixer.primary is None
    assert mixer.init_errors and any(str(primary) in e for e in mixer.init_errors)
    assert mixer.pwm_rate_hz == (50.0,) * 10
    for u in ([0, 0, -0.6, 0.2, -0.1, 0.3], [0.5] * 10, [0, 0, -1, 0, 0, 0]):
        for override in (0, 0x3FF):
            out = mixer.mix(u, override=override, armed=True)
            assert np.array_equal(out.raw, np.zeros(N_CHANNELS, np.float32))
            assert out.pwm_us.tolist() == [1000] * N_CHANNELS
            assert out.errors == mixer.init_errors
    # Not even aux commands come through when mixing is disabled.
    out = mixer.mix([0] * 6, aux={3: ("servo", 0.5), 12: ("motor", 0.5)})
    assert out.pwm_us.tolist() == [1000] * N_CHANNELS
    batch = mixer.mix_batch(np.full((4, 6), 0.3), armed=True)
    assert (batch.raw == 0).all() and (batch.pwm_us == 1000).all()
    assert batch.errors and batch.errors[0] == mixer.init_errors[0]


def test_default_parameters_have_no_mixer():
    mixer = Mixer()
    assert mixer.mixing_enabled is False
    assert Mixer(ParamSet.defaults()).mixing_enabled is False


@pytest.mark.parametrize("secondary", [255, 12, 99])
def test_invalid_secondary_is_the_primary(secondary):
    mixer = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": secondary})
    assert mixer.secondary is mixer.primary
    assert mixer.init_errors == () and mixer.init_warnings == ()
    want = canned_mixer(2).matrix
    for override in (0, 1, 2, 3, 0x3FF):
        assert np.array_equal(mixer.applied_matrix(override), want)


def test_valid_secondary_is_used():
    mixer = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 1})
    assert mixer.secondary is not None and mixer.secondary.id == 1
    assert mixer.primary is not None and mixer.primary.id == 2
    assert mixer.output_types == canned_mixer(2).output_types
    assert mixer.pwm_rate_hz == canned_mixer(2).pwm_rate_hz


def test_canned_primary_with_motor_param_warns():
    mixer = Mixer({"PRIMARY_MIXER": 2, "USE_MOTOR_PARAM": 1})
    assert any("USE_MOTOR_PARAM" in w for w in mixer.init_warnings)
    out = mixer.mix([0, 0, -0.5, 0, 0, 0])
    assert any("USE_MOTOR_PARAM" in w for w in out.warnings)
    batch = mixer.mix_batch([[0, 0, -0.5, 0, 0, 0]])
    assert any("USE_MOTOR_PARAM" in w for w in batch.warnings)
    # Neither without the motor model nor with a custom primary.
    assert Mixer({"PRIMARY_MIXER": 2}).init_warnings == ()
    custom = Mixer({"PRIMARY_MIXER": 11, "USE_MOTOR_PARAM": 1, "PRI_MIXER_OUT_0": 2})
    assert not any("canned" in w for w in custom.init_warnings)


@pytest.mark.parametrize("secondary", [9, 10])
def test_fixed_wing_secondary_warns(secondary):
    mixer = Mixer({"PRIMARY_MIXER": 10, "SECONDARY_MIXER": secondary, "FIXED_WING": 1})
    assert any(str(secondary) in w and "invert" in w for w in mixer.init_warnings)
    assert np.array_equal(mixer.secondary.matrix, canned_mixer(secondary, as_secondary=True).matrix)
    assert any("invert" in w for w in mixer.mix([0] * 6).warnings)
    for quiet in (255, 2, 11):
        m = Mixer({"PRIMARY_MIXER": 10, "SECONDARY_MIXER": quiet, "FIXED_WING": 1})
        assert not any("invert" in w for w in m.init_warnings)


def _rounded_quad_x() -> Mixer:
    """quad_x with its matrix rounded to 4 decimals: Fz entries exactly -1 (the firmware's own
    inverse has them a few ulps from -1, so Fz = -2 gives 2.0000002 on one motor)."""
    t = canned_mixer("quad_x")
    exact = MixerTable("custom", 11, t.output_types, t.pwm_rate_hz, np.round(t.matrix, 4))
    return Mixer.from_tables(exact)


def test_output_above_two_warns_in_mix_and_batch():
    mixer = _rounded_quad_x()
    hot = mixer.mix([0, 0, -3, 0, 0, 0])
    assert hot.max_output == pytest.approx(3.0)
    assert any("Output from mixer is 3" in w and "Check mixer" in w for w in hot.warnings)
    assert hot.pwm_us[:4].tolist() == [2000] * 4
    # Exactly 2 does not warn (strictly above), 1.5 neither.
    assert mixer.mix([0, 0, -2, 0, 0, 0]).warnings == ()
    assert mixer.mix([0, 0, -1.5, 0, 0, 0]).warnings == ()
    rows = [[0, 0, -3, 0, 0, 0], [0, 0, -0.5, 0, 0, 0], [0, 0, -2.5, 0, 0, 0], [0, 0, -2, 0, 0, 0]]
    batch = mixer.mix_batch(rows)
    over = [w for w in batch.warnings if "Check mixer" in w]
    assert len(over) == 1
    assert "2 of 4" in over[0] and "3" in over[0]
    assert mixer.mix_batch(rows[1:2]).warnings == ()


def test_zero_battery_with_motor_model_is_an_error():
    params = {
        "PRIMARY_MIXER": 11,
        "USE_MOTOR_PARAM": 1,
        "PRI_MIXER_OUT_0": 2,
        "PRI_MIXER_OUT_1": 2,
        "PRI_MIXER_2_0": -50000.0,
        "PRI_MIXER_2_1": -20000.0,
    }
    mixer = Mixer(params)
    assert mixer.init_errors == ()
    ok = mixer.mix([0, 0, -1, 0, 0, 0], battery_voltage=12.0)
    assert ok.errors == ()
    assert ok.raw[0] > 0.2 and ok.raw[1] > 0.15
    for v in (0.0, 5e-5):
        out = mixer.mix([0, 0, -1, 0, 0, 0], battery_voltage=v)
        assert any("attery" in e for e in out.errors), out.errors
        # Motor outputs 0, then the armed idle spin.
        assert out.raw[:2].tolist() == [np.float32(0.1)] * 2
    no_spin = Mixer({**params, "ARM_SPIN_MOTORS": 0}).mix([0, 0, -1, 0, 0, 0], battery_voltage=0)
    assert no_spin.raw[:2].tolist() == [0.0, 0.0]
    batch = mixer.mix_batch([[0, 0, -1, 0, 0, 0]] * 3, battery_voltage=[0.0, 12.0, 0.0])
    errs = [e for e in batch.errors if "attery" in e]
    assert len(errs) == 1 and "2 of 3" in errs[0]
    batch = mixer.mix_batch([[0, 0, -1, 0, 0, 0]] * 3, battery_voltage=0.0)
    assert any("3 of 3" in e for e in batch.errors)
    assert mixer.mix_batch([[0, 0, -1, 0, 0, 0]] * 3, battery_voltage=11.1).errors == ()


def test_motor_kv_zero_is_an_error():
    mixer = Mixer(
        {
            "PRIMARY_MIXER": 11,
            "USE_MOTOR_PARAM": 1,
            "MOTOR_KV": 0.0,
            "PRI_MIXER_OUT_0": 2,
            "PRI_MIXER_2_0": -5000.0,
            "ARM_SPIN_MOTORS": 0,
        }
    )
    assert any("MOTOR_KV" in e for e in mixer.init_errors)
    assert mixer.mix([0, 0, -1, 0, 0, 0], battery_voltage=12.0).raw[0] == 0.0


@pytest.mark.parametrize("output", [0, 4, 9])
@pytest.mark.parametrize("code", [4, -1, 7])
def test_bad_output_type_in_custom_header(output, code):
    name = f"PRI_MIXER_OUT_{output}"
    with pytest.raises(ParamError, match=name):
        Mixer({"PRIMARY_MIXER": 11, name: code})
    with pytest.raises(FlightmixError):
        Mixer({"PRIMARY_MIXER": 11, name: code})


@pytest.mark.parametrize(
    "params",
    [{"MIXER": 2}, {"PRIMARY_MIXER": 2, "PRI_MIXER_10_0": 1.0}, {"primary_mixer": 2}],
    ids=["MIXER", "PRI_MIXER_10_0", "lowercase"],
)
def test_unknown_parameter_is_a_param_error(params):
    bad = next(n for n in params if n != "PRIMARY_MIXER")
    with pytest.raises(ParamError, match=bad):
        Mixer(params)


@pytest.mark.parametrize("value", [2.5, "quad", None, True, float("nan")])
def test_bad_parameter_value_is_a_param_error(value):
    with pytest.raises(ParamError, match="PRIMARY_MIXER"):
        Mixer({"PRIMARY_MIXER": value})


# -- RC override and the applied matrix -----------------------------------------------------------


def _custom_pair_params(example_configs):
    cfg = next(
        c
        for c in example_configs
        if c.params["PRIMARY_MIXER"] == 11 and c.params["SECONDARY_MIXER"] == 11
    )
    return cfg.params


def _matrix_from_params(params, prefix):
    return np.array(
        [[params.get(f"{prefix}_MIXER_{a}_{b}", 0.0) for b in range(10)] for a in range(10)],
        dtype=np.float32,
    )


@pytest.mark.parametrize("setup", ["pri2_sec1", "custom_pair"])
def test_applied_matrix_rows_follow_the_override_masks(setup, example_configs):
    if setup == "pri2_sec1":
        mixer = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 1})
        pri = canned_mixer(2).matrix
        sec = canned_mixer(1, as_secondary=True).matrix
    else:
        params = _custom_pair_params(example_configs)
        mixer = Mixer(params)
        pri = _matrix_from_params(params, "PRI")
        sec = _matrix_from_params(params, "SEC")
        assert not np.array_equal(pri[0:3], sec[0:3])
    assert not np.array_equal(pri[3:6], sec[3:6])
    for override in range(1024):
        att = any(override & b for b in ATTITUDE_BITS)
        thr = any(override & b for b in THROTTLE_BITS)
        m = mixer.applied_matrix(override)
        assert m.shape == (10, 10) and m.dtype == np.float32
        assert np.array_equal(m[0:3], (pri if thr else sec)[0:3]), override
        assert np.array_equal(m[3:6], (pri if att else sec)[3:6]), override
        assert np.array_equal(m[6:10], pri[6:10]), override
    assert sum(ATTITUDE_BITS) == 0x1DD and sum(THROTTLE_BITS) == 0x222


def test_applied_matrix_is_a_copy():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    m = mixer.applied_matrix()
    m[:] = 0
    assert mixer.applied_matrix()[2, 0] == canned_mixer(2).matrix[2, 0] != 0
    assert mixer.mix([0, 0, -0.5, 0, 0, 0]).pwm_us[0] == 1500


@pytest.mark.parametrize(
    ("name", "bits"), [("none", 0), ("attitude", 1), ("throttle", 2), ("both", 3)]
)
def test_override_names(name, bits):
    mixer = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 1})
    for spelled in (name, name.upper(), f" {name} "):
        assert np.array_equal(mixer.applied_matrix(spelled), mixer.applied_matrix(bits))
    u = [0.05, -0.1, -0.5, 0.2, -0.15, 0.1]
    by_name = mixer.mix(u, override=name)
    by_int = mixer.mix(u, override=bits)
    assert np.array_equal(_bits(by_name.raw), _bits(by_int.raw))
    assert np.array_equal(mixer.mix(u, override=str(bits)).raw, by_int.raw)
    assert np.array_equal(mixer.mix(u, override=np.int64(bits)).raw, by_int.raw)
    batch = mixer.mix_batch([u, u], override=name)
    assert np.array_equal(_bits(batch.raw[1]), _bits(by_int.raw))
    batch = mixer.mix_batch([u, u], override=np.array([name, str(bits)]))
    assert np.array_equal(_bits(batch.raw), _bits(np.stack([by_int.raw] * 2)))


def test_override_selects_secondary_attitude_in_a_mix():
    # Quad X primary, quad + secondary: a roll command mixes differently without override.
    mixer = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 1})
    u = np.array([0, 0, -0.5, 0.2, 0, 0], dtype=np.float32)
    x = mixer.mix(u, override="attitude").raw[:4]
    plus = mixer.mix(u, override="none").raw[:4]
    np.testing.assert_allclose(x, -0.5 * -1 + 0.2 * canned_mixer(2).matrix[3, :4], atol=1e-6)
    np.testing.assert_allclose(plus, -0.5 * -1 + 0.2 * canned_mixer(1).matrix[3, :4], atol=1e-6)


# -- one mix, step by step ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("params", "axis"),
    [
        ({"PRIMARY_MIXER": 2}, 2),
        ({"PRIMARY_MIXER": 2, "RC_F_AXIS": 0}, 0),
        ({"PRIMARY_MIXER": 6, "RC_F_AXIS": 1, "MOTOR_IDLE_THR": 0.05}, 1),
        ({"PRIMARY_MIXER": 2, "RC_F_AXIS": 7}, 2),
    ],
)
def test_yaw_is_cut_below_idle_throttle(params, axis):
    mixer = Mixer(params)
    idle = float(np.float32(mixer.params.float_value("MOTOR_IDLE_THR")))

    def cmd(throttle, yaw):
        u = [0.0, 0.0, -0.3, 0.05, -0.02, yaw]
        u[axis] = throttle
        return u

    for throttle in (0.0, 0.5 * idle, -0.9 * idle, float(np.nextafter(np.float32(idle), 0))):
        with_yaw = mixer.mix(cmd(throttle, 0.4))
        without = mixer.mix(cmd(throttle, 0.0))
        assert np.array_equal(_bits(with_yaw.raw), _bits(without.raw)), throttle
    keep = (-idle, -2 * idle, -0.5) + ((idle, 2 * idle) if axis != 2 else ())
    for throttle in keep:  # |throttle| >= idle keeps yaw (the comparison is strict)
        with_yaw = mixer.mix(cmd(throttle, 0.4))
        without = mixer.mix(cmd(throttle, 0.0))
        assert not np.array_equal(with_yaw.raw, without.raw), throttle


def test_yaw_cut_applies_when_disarmed_too():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    # The cut happens in the mixer, so the saturation divisor shows it even disarmed.
    a = mixer.mix([0, 0, -0.05, 0, 0, 5.0], armed=False)
    b = mixer.mix([0, 0, -0.05, 0, 0, 5.0], armed=True)
    assert a.max_output == b.max_output == 1.0
    assert mixer.mix([0, 0, -0.5, 0, 0, 5.0], armed=False).max_output > 1.0


def test_no_yaw_cut_on_fixed_wing():
    mixer = Mixer({"PRIMARY_MIXER": 9, "FIXED_WING": 1, "RC_F_AXIS": 0})
    out = mixer.mix([0, 0, 0, 0, 0, 0.4])
    assert out.raw[2] == pytest.approx(0.7, abs=1e-6)  # rudder servo = 0.4 * 0.5 + 0.5


def test_fixed_wing_path_has_no_scaling_no_yaw_cut_no_motor_model():
    # FIXED_WING = 1 with a quad table: plain dot products, clamped per output.
    mixer = Mixer({"PRIMARY_MIXER": 2, "FIXED_WING": 1})
    m = mixer.applied_matrix()
    qx = 0.5 / abs(float(m[3, 0]))
    out = mixer.mix([0, 0, -1, qx, 0, 0])  # unscaled 1.5 and 0.5
    assert out.max_output == 1.0
    assert out.warnings == mixer.init_warnings  # no "Output from mixer" warning
    assert any("FIXED_WING = 1 with the multirotor mixer" in w for w in mixer.init_warnings)
    np.testing.assert_allclose(sorted(out.raw[:4]), [0.5, 0.5, 1, 1], atol=1e-6)  # clamped
    assert np.array_equal(out.pwm_us[:4], _pwm(out.raw[:4]))
    low = mixer.mix([0, 0, -0.05, 0, 0, 0.4])  # |Fz| below idle, yaw still mixed
    np.testing.assert_allclose(low.raw[:4], [0.15, 0.1, 0.15, 0.1], atol=1e-6)
    custom = {
        "PRIMARY_MIXER": 11,
        "FIXED_WING": 1,
        "USE_MOTOR_PARAM": 1,
        "PRI_MIXER_OUT_0": 2,
        "PRI_MIXER_0_0": 0.5,
    }
    out = Mixer(custom).mix([0.8, 0, 0, 0, 0, 0], battery_voltage=0.0)
    assert out.raw[0] == pytest.approx(0.4) and out.errors == ()


def test_disarmed_motors_are_zero_servos_still_move():
    quad = Mixer({"PRIMARY_MIXER": 2})
    out = quad.mix([0, 0, -0.7, 0.1, 0.1, 0.1], armed=False)
    assert out.raw[:4].tolist() == [0.0] * 4 and out.pwm_us[:4].tolist() == [1000] * 4
    armed = quad.mix([0, 0, -0.7, 0.1, 0.1, 0.1], armed=True)
    assert (armed.raw[:4] > 0.5).all()

    plane = Mixer({"PRIMARY_MIXER": 9, "FIXED_WING": 1, "RC_F_AXIS": 0})
    aux = {7: ("servo", -0.5), 8: ("motor", 0.6)}
    u = [0.8, 0, 0, 0.5, -0.25, 0.1]
    off = plane.mix(u, armed=False, aux=aux)
    on = plane.mix(u, armed=True, aux=aux)
    assert off.types[:5] == ("servo", "servo", "servo", "aux", "motor")
    # Servos (mixer and aux) move the same whether armed or not.
    for ch in (0, 1, 2, 7):
        assert off.raw[ch] == on.raw[ch]
    np.testing.assert_allclose(off.raw[[0, 1, 2, 7]], [0.75, 0.375, 0.55, 0.25], atol=1e-6)
    # Motors (mixer throttle and aux motor) are 0 disarmed.
    assert off.raw[4] == 0.0 and off.raw[8] == 0.0
    assert on.raw[4] == pytest.approx(0.8) and on.raw[8] == pytest.approx(0.6)
    batch = plane.mix_batch([u, u], armed=np.array([False, True]), aux=aux)
    assert np.array_equal(batch.raw[0], off.raw) and np.array_equal(batch.raw[1], on.raw)


def test_idle_spin_and_clamping():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    assert mixer.mix([0] * 6).raw[:4].tolist() == [np.float32(0.1)] * 4
    assert mixer.mix([0] * 6).pwm_us[:4].tolist() == [1100] * 4
    off = Mixer({"PRIMARY_MIXER": 2, "ARM_SPIN_MOTORS": 0})
    assert off.mix([0] * 6).raw[:4].tolist() == [0.0] * 4
    assert off.mix([0, 0, 0.5, 0, 0, 0]).raw[:4].tolist() == [0.0] * 4  # negative -> 0


def test_servo_mapping_and_truncation():
    plane = Mixer({"PRIMARY_MIXER": 9, "FIXED_WING": 1, "RC_F_AXIS": 0})
    for qx, want in [(-3.0, 0.0), (-1.0, 0.0), (0.0, 0.5), (1.0, 1.0), (2.5, 1.0)]:
        assert plane.mix([0, 0, 0, qx, 0, 0]).raw[0] == np.float32(want)
    # Truncated, not rounded: a value just below 0.5 is 1499 us.
    out = plane.mix([0, 0, 0, -2e-7, 0, 0])
    assert out.raw[0] < 0.5 and out.pwm_us[0] == 1499


def test_six_values_equal_ten_with_zeros():
    rng = np.random.default_rng(7)
    for primary in (2, 4, 9, 10):
        mixer = Mixer({"PRIMARY_MIXER": primary, "SECONDARY_MIXER": 1})
        for _ in range(25):
            u6 = rng.uniform(-1.2, 1.2, 6)
            override = int(rng.integers(0, 1024))
            a = mixer.mix(u6, override=override)
            b = mixer.mix(np.concatenate([u6, np.zeros(4)]), override=override)
            c = mixer.mix(u6.tolist(), override=override)
            assert np.array_equal(_bits(a.raw), _bits(b.raw))
            assert np.array_equal(_bits(a.raw), _bits(c.raw))
            assert a.max_output == b.max_output
        cmds = rng.uniform(-1, 1, (30, 6))
        b6 = mixer.mix_batch(cmds)
        b10 = mixer.mix_batch(np.hstack([cmds, np.zeros((30, 4))]))
        assert np.array_equal(_bits(b6.raw), _bits(b10.raw))
        assert np.array_equal(b6.pwm_us, b10.pwm_us)


def test_aux_commands_drive_only_aux_outputs():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    aux = {2: ("servo", 0.9), 4: ("S", 0.3), 5: ("M", 0.7), 12: ("motor", 0.25), 13: ("AUX", 0.8)}
    out = mixer.mix([0, 0, -0.5, 0, 0, 0], aux=aux)
    # output 2 is a mixer motor: the aux command (0.9) is ignored
    assert out.raw[2] == pytest.approx(0.5, abs=1e-6)
    assert out.raw[4] == pytest.approx(0.65) and out.raw[5] == pytest.approx(0.7)
    assert out.raw[12] == pytest.approx(0.25) and out.raw[13] == 0.0
    assert out.types[2] == "motor" and out.types[4] == "servo" and out.types[5] == "motor"
    # The same as a 14-long sequence with None for "no command".
    seq = [None] * 14
    for ch, cmd in aux.items():
        seq[ch] = cmd
    assert np.array_equal(mixer.mix([0, 0, -0.5, 0, 0, 0], aux=seq).raw, out.raw)


# -- bad input ------------------------------------------------------------------------------------

NAN = float("nan")
INF = float("inf")


@pytest.mark.parametrize(
    "u",
    [
        [0, 0, NAN, 0, 0, 0],
        [0, 0, 0, 0, 0, INF],
        [0, 0, 0, 0, 0, 0, 0, 0, 0, -INF],
        np.array([0, 0, NAN, 0, 0, 0]),
        np.array([0, 0, 0, 0, 0, 0, 0, 0, 0, INF]),
        [0] * 5,
        [0] * 11,
        [],
        np.zeros(5),
        np.zeros(11),
        np.zeros((1, 6)),
        ["a", 0, 0, 0, 0, 0],
        "abcdef",
        None,
        [None] * 6,
        {"Fz": -0.5},
    ],
    ids=lambda x: repr(x)[:30],
)
def test_bad_command_raises(u):
    mixer = Mixer({"PRIMARY_MIXER": 2})
    with pytest.raises(MixerError):
        mixer.mix(u)
    assert issubclass(MixerError, FlightmixError)


@pytest.mark.parametrize("big", [1e39, -1e39, 3.5e38, float(np.finfo(np.float64).max)])
def test_command_beyond_float32_range_raises(big):
    """A value finite in float64 but infinite in float32 is as bad as inf (it mixes to NaN)."""
    mixer = Mixer({"PRIMARY_MIXER": 2})
    u = [0.0, 0.0, big, 0.0, 0.0, 0.0]
    with pytest.raises(MixerError):
        mixer.mix(u)
    with pytest.raises(MixerError):
        mixer.mix(np.array(u))
    with pytest.raises(MixerError, match=r"row 1\b"):
        mixer.mix_batch([[0.0] * 6, u])


@pytest.mark.parametrize("override", ["sideways", "", -1, 1024, 2**40, True, False, 1.5, None])
def test_bad_override_raises(override):
    mixer = Mixer({"PRIMARY_MIXER": 2})
    with pytest.raises(MixerError, match="override"):
        mixer.mix([0] * 6, override=override)
    with pytest.raises(MixerError, match="override"):
        mixer.mix_batch([[0] * 6], override=override)
    with pytest.raises(MixerError, match="override"):
        mixer.applied_matrix(override)


@pytest.mark.parametrize(
    "aux",
    [
        {14: ("servo", 0.5)},
        {-1: ("servo", 0.5)},
        {"3": ("servo", 0.5)},
        {True: ("servo", 0.5)},
        {3: ("gpio", 0.5)},
        {3: ("G", 0.5)},
        {3: ("banana", 0.5)},
        {3: ("servo", NAN)},
        {3: ("motor", INF)},
        {3: ("servo", "x")},
        {3: 0.5},
        {3: ("servo",)},
        [("servo", 0.1)] * 15,
    ],
    ids=lambda x: repr(x)[:30],
)
def test_bad_aux_raises(aux):
    mixer = Mixer({"PRIMARY_MIXER": 2})
    with pytest.raises(MixerError, match="aux"):
        mixer.mix([0] * 6, aux=aux)
    with pytest.raises(MixerError, match="aux"):
        mixer.mix_batch([[0] * 6], aux=aux)


def test_fourteen_aux_commands_are_fine():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    out = mixer.mix([0] * 6, aux=[("servo", 0.0)] * 14)
    assert out.raw[4:].tolist() == [0.5] * 10


@pytest.mark.parametrize(
    "commands",
    [
        np.zeros((3, 7)),
        np.zeros((3, 5)),
        np.zeros(6),
        np.zeros((2, 3, 6)),
        np.zeros((0,)),
        np.full((2, 6), "a"),
        [[0] * 6, [0] * 5],
        np.zeros((2, 6), dtype=complex),
    ],
    ids=lambda x: repr(x)[:30],
)
def test_bad_batch_shape_raises(commands):
    with pytest.raises(MixerError, match="commands"):
        Mixer({"PRIMARY_MIXER": 2}).mix_batch(commands)


@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_batch_non_finite_names_the_row(bad):
    cmds = np.zeros((5, 6))
    cmds[3, 4] = bad
    with pytest.raises(MixerError, match=r"row 3\b"):
        Mixer({"PRIMARY_MIXER": 2}).mix_batch(cmds)


def test_batch_per_row_arrays_are_checked():
    mixer = Mixer({"PRIMARY_MIXER": 2})
    cmds = np.zeros((4, 6))
    for override in (
        np.zeros(3, int),
        np.zeros(5, int),
        np.array([0, 1, 2, 1024]),
        np.array([0, -1, 0, 0]),
        np.array([0.0, 1.5, 0.0, 0.0]),
        np.array(["none"] * 3),
        np.array(["none", "sideways", "none", "none"]),
    ):
        with pytest.raises(MixerError, match="override"):
            mixer.mix_batch(cmds, override=override)
    whole = mixer.mix_batch(cmds, override=np.array([0.0, 1.0, 2.0, 3.0]))  # integral floats ok
    assert np.array_equal(whole.raw, mixer.mix_batch(cmds, override=np.arange(4)).raw)
    for armed in (np.ones(3, bool), np.ones(5, bool), np.array([0, 1, 2, 0]), np.full(4, 0.5)):
        with pytest.raises(MixerError, match="armed"):
            mixer.mix_batch(cmds, armed=armed)
    for batt in (np.ones(3), np.array([12, NAN, 12, 12]), np.array([12, INF, 12, 12])):
        with pytest.raises(MixerError, match="battery"):
            mixer.mix_batch(cmds, battery_voltage=batt)


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("battery_voltage", NAN),
        ("battery_voltage", "x"),
        ("rho", NAN),
        ("rho", INF),
        ("rho", "air"),
    ],
)
def test_bad_battery_or_rho_raises(name, value):
    mixer = Mixer({"PRIMARY_MIXER": 2})
    with pytest.raises(MixerError, match=name):
        mixer.mix([0] * 6, **{name: value})
    with pytest.raises(MixerError, match=name):
        mixer.mix_batch([[0] * 6], **{name: value})


def test_empty_batch():
    batch = Mixer({"PRIMARY_MIXER": 2}).mix_batch(np.zeros((0, 6)))
    assert batch.raw.shape == (0, N_CHANNELS) and batch.pwm_us.shape == (0, N_CHANNELS)


# -- the pure-Python fallback ---------------------------------------------------------------------

_NO_JIT_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from flightmix import Mixer, jit
    jobs = json.loads(sys.stdin.read())
    out = {"have_jit": jit.HAVE_JIT, "single": [], "batch": []}
    for job in jobs:
        m = Mixer(job["params"])
        aux = {int(k): tuple(v) for k, v in job["aux"].items()} if job["aux"] else None
        kw = dict(battery_voltage=job["battery"], rho=job["rho"], aux=aux)
        o = m.mix(job["u"], override=job["override"], armed=job["armed"], **kw)
        out["single"].append([o.raw.view(np.uint32).tolist(), o.pwm_us.tolist(), o.max_output])
        b = m.mix_batch(np.array(job["batch"]), override=np.array(job["batch_override"]),
                        armed=np.array(job["batch_armed"]), **kw)
        out["batch"].append([b.raw.view(np.uint32).tolist(), b.pwm_us.tolist()])
    print(json.dumps(out))
    """
)


@pytest.mark.subprocess
def test_pure_python_fallback_gives_the_same_bits(example_cases):
    """FLIGHTMIX_NO_JIT=1 in a fresh interpreter: same bits as the compiled kernel, 20 cases."""
    picks = [example_cases[int(i)] for i in np.linspace(0, len(example_cases) - 1, 20)]
    rng = np.random.default_rng(20)
    jobs = []
    for case in picks:
        cfg = case.config
        jobs.append(
            {
                "params": cfg.params,
                "aux": {str(k): list(v) for k, v in (cfg.aux or {}).items()},
                "battery": cfg.battery,
                "rho": cfg.rho,
                "u": case.u,
                "override": case.override,
                "armed": case.armed,
                "batch": rng.uniform(-1.5, 1.5, (8, 10)).tolist(),
                "batch_override": rng.integers(0, 1024, 8).tolist(),
                "batch_armed": rng.integers(0, 2, 8).astype(bool).tolist(),
            }
        )
    env = dict(os.environ)
    env["FLIGHTMIX_NO_JIT"] = "1"
    src = str(pathlib.Path(flightmix.__file__).resolve().parents[1])
    env["PYTHONPATH"] = os.pathsep.join([src, env.get("PYTHONPATH", "")])
    t0 = time.monotonic()
    proc = subprocess.run(
        [sys.executable, "-c", _NO_JIT_SCRIPT],
        input=json.dumps(jobs),
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert time.monotonic() - t0 < 30
    got = json.loads(proc.stdout)
    assert got["have_jit"] is False
    try:
        import numba  # noqa: F401
    except ImportError:  # pragma: no cover
        pass
    else:
        assert jit.HAVE_JIT is True  # this process compares against the compiled kernel
        jit.load()
    for job, case, (raw_bits, pwm, peak), (b_raw, b_pwm) in zip(
        jobs, picks, got["single"], got["batch"], strict=True
    ):
        m = Mixer(case.config.params)
        kw = case.config.mix_kwargs()
        o = m.mix(case.u, override=case.override, armed=case.armed, **kw)
        assert _bits(o.raw).tolist() == raw_bits, case.id
        assert o.pwm_us.tolist() == pwm, case.id
        assert o.max_output == peak, case.id
        b = m.mix_batch(
            np.array(job["batch"]),
            override=np.array(job["batch_override"]),
            armed=np.array(job["batch_armed"]),
            **kw,
        )
        assert _bits(b.raw).tolist() == b_raw, case.id
        assert b.pwm_us.tolist() == b_pwm, case.id


def test_review_fixes_warnings_and_errors():
    # K_V only matters where the motor model runs: not on the fixed-wing path
    fw = Mixer({"PRIMARY_MIXER": 9, "FIXED_WING": 1, "USE_MOTOR_PARAM": 1, "MOTOR_KV": 0})
    assert not any("MOTOR_KV" in e for e in fw.init_errors)
    mr = Mixer({"PRIMARY_MIXER": 11, "USE_MOTOR_PARAM": 1, "MOTOR_KV": 0, "PRI_MIXER_OUT_0": 2})
    assert any("MOTOR_KV" in e for e in mr.init_errors)
    # a driven output at 0 Hz, DShot rates, ESC calibration, FIXED_WING mismatch
    m = Mixer({"PRIMARY_MIXER": 11, "PRI_MIXER_OUT_0": 2, "PRI_MIXER_OUT_1": 1,
               "PRI_MIXER_PWM_1": 600000})  # fmt: skip
    assert any("PRI_MIXER_PWM_0 = 0" in w for w in m.init_warnings)
    assert any("PRI_MIXER_PWM_1 = 600000 selects DShot" in w for w in m.init_warnings)
    assert any("ESC calibration" in w for w in Mixer({"PRIMARY_MIXER": 0}).init_warnings)
    assert any("FIXED_WING = 0" in w for w in Mixer({"PRIMARY_MIXER": 10}).init_warnings)
    assert Mixer({"PRIMARY_MIXER": 2}).init_warnings == ()
    # a custom secondary does not read the (primary's) header
    sec = Mixer({"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 11, "PRI_MIXER_OUT_3": 7})
    assert sec.primary is not None and sec.primary.id == 2
    # armed must be a flag, not any truthy value
    with pytest.raises(MixerError, match="armed"):
        Mixer({"PRIMARY_MIXER": 2}).mix([0, 0, -0.5, 0, 0, 0], armed="no")  # type: ignore[arg-type]
    batch = Mixer({"PRIMARY_MIXER": 2}).mix_batch(np.zeros((3, 6)), armed=np.int64(0))
    assert (batch.raw == 0).all()


def test_yaw_cut_warning_only_when_the_command_is_below_the_idle_threshold():
    """With USE_MOTOR_PARAM = 1 the firmware drops Qz while |Fz| < MOTOR_IDLE_THR (newtons
    against a throttle fraction): say so for the commands it happens to, never for the rest."""
    physical = {"PRIMARY_MIXER": 11, "USE_MOTOR_PARAM": 1, "MOTOR_IDLE_THR": 0.1,
                "PRI_MIXER_OUT_0": 2, "PRI_MIXER_2_0": -17000.0, "PRI_MIXER_5_0": 1e6}  # fmt: skip
    mixer = Mixer(physical)
    assert not any("yaw" in w for w in mixer.init_warnings)
    assert not any("yaw" in w for w in mixer.mix([0, 0, -15.0, 0, 0, 0.1]).warnings)
    assert not any("yaw" in w for w in mixer.mix([0, 0, 0.05, 0, 0, 0]).warnings)  # no yaw asked
    cut = [w for w in mixer.mix([0, 0, -0.05, 0, 0, 0.1]).warnings if "yaw" in w]
    assert len(cut) == 1 and "MOTOR_IDLE_THR = 0.1" in cut[0] and "|Fz|" in cut[0]
    batch = mixer.mix_batch([[0, 0, -15, 0, 0, 0.1], [0, 0, -0.05, 0, 0, 0.1], [0, 0, 0, 0, 0, 0]])
    assert [w for w in batch.warnings if "yaw" in w] == [
        w.replace("the command", "1 of 3 commands") for w in cut
    ]
    # Without the motor model the cut compares like with like: nothing to say.
    assert not any("yaw" in w for w in Mixer({"PRIMARY_MIXER": 2}).mix([0, 0, 0, 0, 0, 1]).warnings)


_INTERPRETED_SCRIPT = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    from flightmix import Mixer, jit
    jit.INTERPRETED_CALLS = 10**9  # every single mix of this process runs as Python
    jobs = json.loads(sys.stdin.read())
    out = []
    for job in jobs:
        m = Mixer(job["params"])
        aux = {int(k): tuple(v) for k, v in job["aux"].items()} if job["aux"] else None
        kw = dict(battery_voltage=job["battery"], rho=job["rho"], aux=aux)
        o = m.mix(job["u"], override=job["override"], armed=job["armed"], **kw)
        out.append([o.raw.view(np.uint32).tolist(), o.pwm_us.tolist(), o.max_output])
    print(json.dumps({"numba_loaded": jit.loaded() or "numba" in sys.modules, "single": out}))
    """
)


@pytest.mark.subprocess
@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_single_mixes_before_numba_loads_give_the_compiled_bits(example_cases):
    """The first single mixes of a process run as Python while numba is not loaded
    (flightmix.jit): on every firmware example, the bits of the compiled kernel."""
    jobs = [
        {
            "params": c.config.params,
            "aux": {str(k): list(v) for k, v in (c.config.aux or {}).items()},
            "battery": c.config.battery,
            "rho": c.config.rho,
            "u": c.u,
            "override": c.override,
            "armed": c.armed,
        }
        for c in example_cases
    ]
    proc = subprocess.run(
        [sys.executable, "-c", _INTERPRETED_SCRIPT],
        input=json.dumps(jobs),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got["numba_loaded"] is False
    jit.load()
    for case, (raw_bits, pwm, peak) in zip(example_cases, got["single"], strict=True):
        o = Mixer(case.config.params).mix(
            case.u, override=case.override, armed=case.armed, **case.config.mix_kwargs()
        )
        assert _bits(o.raw).tolist() == raw_bits, case.id
        assert o.pwm_us.tolist() == pwm, case.id
        assert o.max_output == peak, case.id
