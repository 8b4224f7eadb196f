"""Allocation strategies: bounds, exactness, hand-computed saturation cases, firmware bits."""

from __future__ import annotations

import numpy as np
import pytest

from flightmix.alloc._base import pinv_mixer
from flightmix.alloc._firmware import FirmwareAllocator
from flightmix.alloc._strategies import STRATEGY_NAMES, strategy
from flightmix.analysis._attainable import sample_polytope, torque_slice, zonotope_halfspaces
from flightmix.errors import AllocationError
from flightmix.firmware._canned import canned_mixer
from flightmix.model._effectiveness import thrust_torque_rows

R = 0.7071  # the canned tables' arm factor


def canned_w(name: str) -> np.ndarray:
    e = np.asarray(canned_mixer(name).effectiveness, dtype=np.float64)[:6]
    cols = [i for i in range(e.shape[1]) if np.any(e[:, i] != 0)]
    return thrust_torque_rows(e[:, cols])


def wanted_points(w: np.ndarray, fz: float, count: int, seed: int) -> np.ndarray:
    """Attainable wrenches at ``fz`` and a ring of unattainable ones (1.5 x the set)."""
    sl = torque_slice(zonotope_halfspaces(w, 0.1, 1.0), fz)
    inside = sample_polytope(sl.halfspaces, sl.vertices, count, seed=seed)
    out = np.vstack([inside, 1.5 * sl.vertices])
    return np.hstack([np.full((out.shape[0], 1), fz), out])


@pytest.mark.parametrize("name", ["quad_x", "hex_x", "octo_x", "x8"])
@pytest.mark.parametrize("fz_fraction", [0.3, 0.7])
def test_every_strategy_stays_in_bounds_and_exact_when_it_should(
    name: str, fz_fraction: float
) -> None:
    w = canned_w(name)
    fz = -fz_fraction * float(np.abs(w[0]).sum())
    wanted = wanted_points(w, fz, 400, seed=7)
    n_in = 400
    p = pinv_mixer(w, np.full(w.shape[1], 0.1), np.ones(w.shape[1]))
    mix = wanted @ p.T
    linear_ok = np.all((mix >= 0.1) & (mix <= 1.0), axis=1)
    rp = wanted[:, :3] @ p[:, :3].T
    rp_ok = np.all((rp >= 0.1) & (rp <= 1.0), axis=1)
    for s in STRATEGY_NAMES:
        out = strategy(s, w, 0.1, 1.0).allocate_batch(wanted)
        assert np.all(out.commands >= 0.1) and np.all(out.commands <= 1.0), s
        assert np.allclose(out.delivered, out.commands @ w.T)
        exact = np.all(np.abs(out.delivered - wanted) <= 1e-5, axis=1)
        if s == "optimal":
            assert exact[:n_in].all()  # every attainable wrench is delivered
            assert not exact[n_in:].any()
        elif s == "px4":  # airmode 0: thrust+roll+pitch first, then yaw
            assert exact[linear_ok & rp_ok].all()
        elif s == "ardupilot":  # yaw is allowed what fits at ArduPilot's "best" collective
            u = -fz / float(-w[0].sum())  # every motor's output at this collective
            best = min(0.55, max(u, 0.5 * (u + 0.55)))  # min(mid-range, throttle_avg_max)
            at_best = wanted.copy()
            at_best[:, 0] = best * float(w[0].sum())
            mb = at_best @ p.T
            yaw_ok = np.all((mb >= 0.1 - 1e-12) & (mb <= 1.0 + 1e-12), axis=1)
            assert exact[linear_ok & yaw_ok].all()
        else:  # the pseudo-inverse mix inside the bounds: nothing to fix, delivered exactly
            assert exact[linear_ok].all(), s


@pytest.mark.parametrize("airmode", [0, 1, 2])
def test_px4_variants_exact_inside(airmode: int) -> None:
    w = canned_w("hex_x")
    wanted = wanted_points(w, -0.5, 300, seed=3)
    p = pinv_mixer(w, np.full(6, 0.1), np.ones(6))
    full = wanted @ p.T
    rp = wanted[:, :3] @ p[:, :3].T
    ok = np.all((full >= 0.1) & (full <= 1), axis=1)
    if airmode != 2:
        ok &= np.all((rp >= 0.1) & (rp <= 1), axis=1)
    out = strategy("px4", w, 0.1, 1.0, airmode=airmode).allocate_batch(wanted)
    assert np.all(np.abs(out.delivered - wanted)[ok] <= 1e-9)
    assert np.all((out.commands >= 0.1) & (out.commands <= 1.0))


# -- hand-computed saturation: quad X on [0, 1], Fz = -0.9 (every motor 0.9), roll 0.5 --------
# Roll moves motors 3, 4 up and 1, 2 down by 0.5 / (4 x 0.7071) = 0.17678: 1.07678 and 0.72322.
ROLL_STEP = 0.5 / (4 * R)
WANTED = np.array([-0.9, 0.5, 0.0, 0.0])
SHIFTED_FZ = -0.25 * (2 * 1.0 + 2 * (1.0 - 2 * ROLL_STEP))  # the thrust moved down to fit


@pytest.mark.parametrize("name", ["px4", "betaflight", "ardupilot"])
def test_thrust_gives_way_to_roll(name: str) -> None:
    """PX4 (airmode 0: thrust reduced, never raised), Betaflight (throttle shifted into
    [0.17678, 0.82322]) and ArduPilot (thrust above 1 - rp_high cut) all keep the roll and
    lower the motors by 0.07678: 1.0 and 0.64645, Fz = -0.82322."""
    out = strategy(name, canned_w("quad_x"), 0.0, 1.0).allocate(WANTED)
    assert np.allclose(np.sort(out.commands), [1 - 2 * ROLL_STEP] * 2 + [1.0] * 2, atol=1e-7)
    assert out.delivered[1] == pytest.approx(0.5, abs=1e-4)  # 7071e-4 table rounding
    assert out.delivered[0] == pytest.approx(SHIFTED_FZ, abs=1e-7)


def test_optimal_priorities_by_hand() -> None:
    w = canned_w("quad_x")
    thrust_first = strategy("optimal", w, 0.0, 1.0).allocate(WANTED)
    # Fz kept at -0.9: the high motors reach 1 at roll 0.1 x 4 x 0.7071 = 0.28284
    assert thrust_first.delivered[0] == pytest.approx(-0.9, abs=1e-9)
    assert thrust_first.delivered[1] == pytest.approx(0.1 * 4 * R * R / R, rel=1e-6)
    assert thrust_first.delivered[2:] == pytest.approx([0.0, 0.0], abs=1e-9)
    attitude_first = strategy("optimal", w, 0.0, 1.0, priority="attitude").allocate(WANTED)
    assert attitude_first.delivered[1] == pytest.approx(0.5, rel=1e-6)
    assert attitude_first.delivered[0] == pytest.approx(SHIFTED_FZ, rel=1e-6)


def test_optimal_single_and_batch_agree() -> None:
    w = canned_w("octo_x")
    wanted = wanted_points(w, -0.5, 50, seed=11)
    a = strategy("optimal", w, 0.1, 1.0)
    batch = a.allocate_batch(wanted).commands
    for k in range(0, wanted.shape[0], 7):
        assert np.allclose(a.allocate(wanted[k]).commands, batch[k], atol=1e-12)


def test_firmware_is_the_kernel_bit_for_bit() -> None:
    w = canned_w("hex_x")
    a = FirmwareAllocator(w, 0.1, 1.0)
    wanted = wanted_points(w, -0.6, 200, seed=2)
    cmd = np.zeros((wanted.shape[0], 6))
    cmd[:, 2:6] = wanted
    raw = a.mixer.mix_batch(cmd, override=0x3).raw[:, :6]
    out = a.allocate_batch(wanted)
    assert np.array_equal(out.commands, raw.astype(np.float64))
    one = a.allocate(wanted[5])
    assert np.array_equal(one.commands, raw[5].astype(np.float64))


def test_firmware_of_a_canned_mixer_saturates_like_the_board() -> None:
    """Quad X canned, Fz = -0.9 and roll 0.5: the board divides by the largest output 1.07678,
    so every motor shrinks and the roll falls short."""
    from flightmix.firmware._mixer import Mixer

    w = canned_w("quad_x")
    mixer = Mixer({"PRIMARY_MIXER": 2, "MOTOR_IDLE_THR": 0.0, "ARM_SPIN_MOTORS": 0})
    a = FirmwareAllocator.from_mixer(mixer, w, 0.0, 1.0, [0, 1, 2, 3])
    out = a.allocate(WANTED)
    top = 0.9 + ROLL_STEP
    assert np.allclose(np.sort(out.commands), [(0.9 - ROLL_STEP) / top] * 2 + [1.0] * 2,
                       atol=1e-6)  # fmt: skip
    assert out.delivered[1] == pytest.approx(0.5 / top, rel=1e-4)


def test_bad_input_is_an_allocation_error() -> None:
    w = canned_w("quad_x")
    with pytest.raises(AllocationError, match="unknown allocation strategy"):
        strategy("mystery", w, 0.0, 1.0)
    with pytest.raises(AllocationError, match="MC_AIRMODE"):
        strategy("px4", w, 0.0, 1.0, airmode=5)
    with pytest.raises(AllocationError, match="DesaturationRules"):
        strategy("px4", w, 0.0, 1.0, rules=0.2)
    with pytest.raises(AllocationError, match="bounds"):
        strategy("optimal", w, 1.0, 0.0)
    with pytest.raises(AllocationError, match="finite"):
        strategy("optimal", w, 0.0, 1.0).allocate([np.nan, 0, 0, 0])
    with pytest.raises(AllocationError, match="idle"):
        FirmwareAllocator(w, 0.0, 2.0)


@pytest.mark.parametrize("airmode", [0, 1, 2])
def test_px4_single_command_loop_equals_batch(airmode: int) -> None:
    w = canned_w("octo_x")
    wanted = wanted_points(w, -0.4, 60, seed=5)
    a = strategy("px4", w, 0.1, 1.0, airmode=airmode)
    batch = a.allocate_batch(wanted).commands
    for k in range(wanted.shape[0]):  # one kernel: the same bits
        assert np.array_equal(a.allocate(wanted[k]).commands, batch[k])


@pytest.mark.parametrize("airmode", [False, True])
def test_betaflight_single_command_loop_equals_batch(airmode: bool) -> None:
    w = canned_w("hex_x")
    wanted = wanted_points(w, -0.4, 60, seed=6)
    wanted[::3, 0] = -0.9  # high throttle: the shift without airmode too
    a = strategy("betaflight", w, 0.1, 1.0, airmode=airmode)
    batch = a.allocate_batch(wanted).commands
    for k in range(wanted.shape[0]):
        assert np.allclose(a.allocate(wanted[k]).commands, batch[k], atol=1e-12, rtol=0)


@pytest.mark.parametrize("name", ["quad_x", "octo_x"])
def test_ardupilot_single_command_loop_equals_batch(name: str) -> None:
    w = canned_w(name)
    wanted = wanted_points(w, -0.6, 60, seed=8)
    wanted[::4, 0] *= 0.3  # low throttle: the attitude-first raise
    a = strategy("ardupilot", w, 0.1, 1.0)
    batch = a.allocate_batch(wanted).commands
    for k in range(wanted.shape[0]):
        assert np.allclose(a.allocate(wanted[k]).commands, batch[k], atol=1e-12, rtol=0)
