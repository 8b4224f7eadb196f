"""Properties of the firmware mixer that hold for every command (hypothesis).

- A batch row equals the single mix of that command, bit for bit (serial and parallel kernels).
- A batch gives the same rows whatever its size (split into chunks, the rows do not change).
- Pulse widths are in [1000, 2000] and are trunc(float32(clip(raw, 0, 1)) * 1000 + 1000) in float32;
  motors are in [0, 1] (at least the idle throttle with ARM_SPIN_MOTORS) when armed and 0 when
  disarmed; servos are in [0, 1]; outputs nothing drives stay 0.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from flightmix import Mixer, MixerError
from flightmix.firmware import _kernel as kernel

N_CHANNELS = 14
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float32).view(np.uint32)


def _pwm(raw: np.ndarray) -> np.ndarray:
    """Pulse width computed independently with numpy float32 (truncation, not rounding)."""
    c = np.clip(np.asarray(raw, dtype=np.float32), np.float32(0), np.float32(1)).astype(np.float32)
    us = c * np.float32(1000)
    assert us.dtype == np.float32
    us = us + np.float32(1000)
    assert us.dtype == np.float32
    return np.trunc(us).astype(np.int32)


@st.composite
def mixer_params(draw: st.DrawFn) -> dict[str, Any]:
    primary = draw(st.integers(0, 10))
    params: dict[str, Any] = {
        "PRIMARY_MIXER": primary,
        "SECONDARY_MIXER": draw(st.sampled_from([*range(11), 255])),
        "MOTOR_IDLE_THR": draw(st.sampled_from([0.0, 0.05, 0.1, 0.2])),
        "ARM_SPIN_MOTORS": draw(st.integers(0, 1)),
        "RC_F_AXIS": draw(st.integers(0, 2)),
    }
    if primary in (9, 10) and draw(st.booleans()):
        params["FIXED_WING"] = 1
        for rev in ("REV_AILERON", "REV_ELEVATOR", "REV_RUDDER"):
            params[rev] = draw(st.integers(0, 1))
    return params


AUX = st.none() | st.dictionaries(
    st.integers(0, 13),
    st.tuples(
        st.sampled_from(["aux", "servo", "motor", "S", "M"]),
        st.floats(-2, 2, allow_nan=False, width=32),
    ),
    max_size=6,
)


@st.composite
def command_batches(draw: st.DrawFn, max_rows: int = 40) -> dict[str, Any]:
    n = draw(st.integers(1, max_rows))
    width = draw(st.sampled_from([6, 10]))
    values = st.floats(-3, 3, allow_nan=False, allow_infinity=False, width=32) | st.sampled_from(
        [0.0, -1.0, 1.0, 0.1, -0.1, 0.05, 0.2, -0.2]
    )
    commands = draw(hnp.arrays(np.float64, (n, width), elements=values))
    overrides = draw(hnp.arrays(np.int64, (n,), elements=st.integers(0, 1023)))
    armed = draw(hnp.arrays(np.bool_, (n,)))
    return {"commands": commands, "overrides": overrides, "armed": armed, "aux": draw(AUX)}


def _row_by_row(mixer: Mixer, b: dict[str, Any]):
    rows = [
        mixer.mix(u, override=int(o), armed=bool(a), aux=b["aux"])
        for u, o, a in zip(b["commands"], b["overrides"], b["armed"], strict=True)
    ]
    raw = np.stack([r.raw for r in rows])
    pwm = np.stack([r.pwm_us for r in rows])
    peak = np.array([r.max_output for r in rows], dtype=np.float32)
    return raw, pwm, peak, rows[0].types


def _check_invariants(mixer: Mixer, raw: np.ndarray, pwm: np.ndarray, armed: np.ndarray, types):
    assert raw.dtype == np.float32 and pwm.dtype == np.int32
    assert ((pwm >= 1000) & (pwm <= 2000)).all()
    assert np.array_equal(pwm, _pwm(raw))
    idle = np.float32(mixer.params.float_value("MOTOR_IDLE_THR"))
    spin = mixer.params.int_value("ARM_SPIN_MOTORS") != 0
    for ch, t in enumerate(types):
        col = raw[:, ch]
        if t == "motor":
            assert (col[~armed] == 0).all(), ch
            on = col[armed]
            assert ((on >= 0) & (on <= 1)).all(), ch
            if spin and mixer.mixing_enabled:
                assert (on >= min(idle, np.float32(1))).all(), ch
        elif t == "servo":
            assert ((col >= 0) & (col <= 1)).all(), ch
        else:  # aux (no command) and gpio outputs are never written
            assert (col == 0).all(), (ch, t)


@SETTINGS
@given(params=mixer_params(), b=command_batches(), scalar=st.booleans())
def test_batch_equals_row_by_row(params, b, scalar):
    mixer = Mixer(params)
    raw1, pwm1, peak1, types = _row_by_row(mixer, b)
    if scalar:  # one override and armed flag for every row
        o, a = int(b["overrides"][0]), bool(b["armed"][0])
        b = {
            **b,
            "overrides": np.full_like(b["overrides"], o),
            "armed": np.full_like(b["armed"], a),
        }
        raw1, pwm1, peak1, types = _row_by_row(mixer, b)
        batch = mixer.mix_batch(b["commands"], override=o, armed=a, aux=b["aux"])
    else:
        batch = mixer.mix_batch(
            b["commands"], override=b["overrides"], armed=b["armed"], aux=b["aux"]
        )
    assert batch.types == types
    assert np.array_equal(_bits(batch.raw), _bits(raw1))
    assert np.array_equal(batch.pwm_us, pwm1)
    assert np.array_equal(_bits(batch.max_output), _bits(peak1))
    _check_invariants(mixer, batch.raw, batch.pwm_us, b["armed"], types)


@SETTINGS
@given(params=mixer_params(), b=command_batches(max_rows=60), data=st.data())
def test_batch_rows_do_not_depend_on_batch_size(params, b, data):
    mixer = Mixer(params)
    n = len(b["commands"])
    whole = mixer.mix_batch(b["commands"], override=b["overrides"], armed=b["armed"], aux=b["aux"])
    cuts = sorted(data.draw(st.sets(st.integers(1, max(1, n - 1)), max_size=5)) if n > 1 else [])
    bounds = [0, *cuts, n]
    raw_parts, pwm_parts, peak_parts = [], [], []
    for lo, hi in itertools.pairwise(bounds):
        part = mixer.mix_batch(
            b["commands"][lo:hi],
            override=b["overrides"][lo:hi],
            armed=b["armed"][lo:hi],
            aux=b["aux"],
        )
        raw_parts.append(part.raw)
        pwm_parts.append(part.pwm_us)
        peak_parts.append(part.max_output)
    assert np.array_equal(_bits(np.concatenate(raw_parts)), _bits(whole.raw))
    assert np.array_equal(np.concatenate(pwm_parts), whole.pwm_us)
    assert np.array_equal(_bits(np.concatenate(peak_parts)), _bits(whole.max_output))


@SETTINGS
@given(
    params=mixer_params(),
    u=hnp.arrays(np.float64, (10,), elements=st.floats(-3, 3)),
    override=st.integers(0, 1023),
    armed=st.booleans(),
    aux=AUX,
)
def test_single_mix_invariants(params, u, override, armed, aux):
    mixer = Mixer(params)
    out = mixer.mix(u, override=override, armed=armed, aux=aux)
    _check_invariants(mixer, out.raw[None, :], out.pwm_us[None, :], np.array([armed]), out.types)
    assert out.max_output >= 1.0
    # Disarming changes motors only.
    other = mixer.mix(u, override=override, armed=not armed, aux=aux)
    not_motor = np.array([t != "motor" for t in out.types])
    assert np.array_equal(_bits(out.raw[not_motor]), _bits(other.raw[not_motor]))


# -- the parallel kernel (large N), with a fixed seed ---------------------------------------------


@pytest.fixture
def kernel_calls(monkeypatch):
    calls = {"parallel": 0, "serial": 0}
    parallel, serial = kernel.mix_many_parallel, kernel.mix_many_serial

    def spy_parallel(*args):
        calls["parallel"] += 1
        return parallel(*args)

    def spy_serial(*args):
        calls["serial"] += 1
        return serial(*args)

    monkeypatch.setattr(kernel, "mix_many_parallel", spy_parallel)
    monkeypatch.setattr(kernel, "mix_many_serial", spy_serial)
    return calls


@pytest.mark.parametrize(
    "params",
    [
        {"PRIMARY_MIXER": 2, "SECONDARY_MIXER": 1},
        {"PRIMARY_MIXER": 7, "SECONDARY_MIXER": 4, "ARM_SPIN_MOTORS": 0},
        {"PRIMARY_MIXER": 10, "SECONDARY_MIXER": 9, "FIXED_WING": 1, "RC_F_AXIS": 0},
        {"PRIMARY_MIXER": 0},
    ],
    ids=["quadx+quad+", "y6+hexx", "vtail+aetr", "esc"],
)
def test_parallel_kernel_equals_single_mixes(params, kernel_calls):
    rng = np.random.default_rng(8192 + params["PRIMARY_MIXER"])
    n = 10_000
    commands = rng.uniform(-1.5, 1.5, (n, 10))
    commands[rng.random(n) < 0.2, 5] = 0.0
    commands[rng.random(n) < 0.1, 2] = 0.05  # below idle: yaw cut
    overrides = rng.integers(0, 1024, n)
    armed = rng.random(n) < 0.8
    aux = {8: ("servo", 0.25), 9: ("motor", 0.4), 12: ("motor", 0.3), 13: ("servo", -0.6)}
    mixer = Mixer(params)

    big = mixer.mix_batch(commands, override=overrides, armed=armed, aux=aux)
    assert kernel_calls == {"parallel": 1, "serial": 0}

    singles = [
        mixer.mix(u, override=int(o), armed=bool(a), aux=aux)
        for u, o, a in zip(commands, overrides, armed, strict=True)
    ]
    assert np.array_equal(_bits(big.raw), _bits(np.stack([s.raw for s in singles])))
    assert np.array_equal(big.pwm_us, np.stack([s.pwm_us for s in singles]))
    assert np.array_equal(
        _bits(big.max_output), _bits(np.array([s.max_output for s in singles], np.float32))
    )

    # The same rows through the serial kernel, in small chunks (one of a single row).
    bounds = [0, 1, *range(1000, n, 1000), n]
    parts = [
        mixer.mix_batch(commands[lo:hi], override=overrides[lo:hi], armed=armed[lo:hi], aux=aux)
        for lo, hi in itertools.pairwise(bounds)
    ]
    assert kernel_calls == {"parallel": 1, "serial": len(parts)}
    assert np.array_equal(_bits(np.concatenate([p.raw for p in parts])), _bits(big.raw))
    assert np.array_equal(np.concatenate([p.pwm_us for p in parts]), big.pwm_us)
    _check_invariants(mixer, big.raw, big.pwm_us, armed, big.types)


def test_parallel_kernel_with_scalar_override_and_float32_input(kernel_calls):
    rng = np.random.default_rng(1)
    commands = rng.uniform(-1, 0.2, (9000, 6)).astype(np.float32)
    mixer = Mixer({"PRIMARY_MIXER": 6, "SECONDARY_MIXER": 5})
    big = mixer.mix_batch(commands, override="none", armed=True)
    per_row = mixer.mix_batch(
        commands, override=np.zeros(9000, np.int64), armed=np.ones(9000, bool)
    )
    assert kernel_calls["parallel"] == 2
    assert np.array_equal(_bits(big.raw), _bits(per_row.raw))
    for i in rng.integers(0, 9000, 200):
        s = mixer.mix(commands[i], override=0)
        assert np.array_equal(_bits(big.raw[i]), _bits(s.raw)), i


@pytest.mark.parametrize("rows", [300, 5000], ids=["serial", "parallel"])
def test_a_bad_command_inside_a_block_names_its_row_and_first_input(rows):
    """The kernel mixes blocks of commands stage by stage; the first unfit input of the first
    unfit row is the one reported, wherever in a block it is, and a float64 just above the
    largest float32 (which would round to it) is refused as the board's link would."""
    rng = np.random.default_rng(rows)
    commands = rng.uniform(-0.5, 0.5, (rows, 6))
    bad_row = rows // 2 + 7  # inside a block, not on its boundary
    commands[bad_row, 3] = float(np.finfo(np.float32).max) * (1 + 2**-30)
    commands[bad_row, 5] = np.nan  # later in the same row: not the one named
    commands[rows - 1, 0] = np.inf  # a later row: not the one named
    mixer = Mixer({"PRIMARY_MIXER": 2})
    with pytest.raises(MixerError, match=rf"^commands: row {bad_row} input 3 \(Qx\): "):
        mixer.mix_batch(commands)
    # The rows before it are mixed as they are on their own.
    good = mixer.mix_batch(commands[:bad_row])
    for i in (0, bad_row - 1):
        assert np.array_equal(_bits(good.raw[i]), _bits(mixer.mix(commands[i]).raw))
