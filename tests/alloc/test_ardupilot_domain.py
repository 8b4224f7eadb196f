"""The ``ardupilot`` strategy clamps its inputs as ArduPilot does: the throttle to [0, 1]
(``AP_MotorsMatrix::output_armed_stabilizing``; ``get_throttle_avg_max`` clamps its input too)
and the yaw to its whole input range; checked against a straight transcription of ArduPilot's
arithmetic in its own variables (throttle 0..1, factors times inputs) on symmetric frames,
where the two forms are the same, through the numpy batch and the single-command loop."""

from __future__ import annotations

import numpy as np
import pytest

from flightmix.alloc._strategies import strategy
from flightmix.firmware._canned import canned_mixer
from flightmix.model._effectiveness import thrust_torque_rows


def canned_w(name: str) -> np.ndarray:
    e = np.asarray(canned_mixer(name).effectiveness, dtype=np.float64)[:6]
    cols = [i for i in range(e.shape[1]) if np.any(e[:, i] != 0)]
    return thrust_torque_rows(e[:, cols])


def ardupilot_reference(
    w: np.ndarray, wanted: np.ndarray, hover: float, mix: float = 0.5, headroom: float = 200.0
) -> np.ndarray:
    """ArduPilot's output_armed_stabilizing for a symmetric frame on bounds [0, 1] (every motor
    ``throttle + rp_i + yaw * yaw_factor_i``, throttle = -Fz x the per-motor thrust column).
    ``wanted`` (N, 4): Fz, Qx, Qy, Qz; returns (N, n) motor outputs in [0, 1]."""
    p = np.linalg.pinv(w)
    v = -p[:, 0]
    assert np.allclose(v, v[0])  # symmetric: ArduPilot's throttle is T v
    yf = p[:, 3]
    peak = np.abs(yf).max()
    out = []
    for fz, qx, qy, qz in wanted:
        throttle = min(max(-fz * v[0], 0.0), 1.0)  # output_armed_stabilizing
        avg_in = min(max(throttle, 0.0), 1.0)  # get_throttle_avg_max
        avg_max = max(avg_in, avg_in * max(0.0, 1.0 - mix) + hover * mix)
        avg_max = min(max(avg_max, throttle), 1.0)
        best = min(0.5, avg_max)
        rp = p[:, 1] * qx + p[:, 2] * qy
        yaw_in = qz * peak / 0.5  # ArduPilot's yaw input: 1 moves the busiest motor by 0.5
        factor = yf / peak * 0.5  # ArduPilot's yaw factors (largest 0.5)
        allowed = 1.0
        for i in range(len(v)):
            at_best = best + rp[i]
            room = 1.0 - at_best if yaw_in * factor[i] > 0 else at_best
            allowed = min(allowed, max(room, 0.0) / abs(factor[i]))
        allowed = max(allowed, headroom * 0.001)
        yaw_in = min(max(yaw_in, -allowed), allowed)
        rpy = rp + yaw_in * factor
        low = min(1.0, rpy.min())
        high = max(-1.0, rpy.max())
        scale = 1.0
        if high - low > 1.0:
            scale = 1.0 / (high - low)
        if avg_max + low < 0:
            scale = min(scale, -avg_max / low)
        high *= scale
        low *= scale
        best = -low
        adj = throttle - best
        if scale < 1.0 or adj < 0.0:
            adj = 0.0
        elif adj > 1.0 - (best + high):
            adj = 1.0 - (best + high)
        out.append(np.clip(best + adj + scale * rpy, 0.0, 1.0))
    return np.array(out)


def quad_x_example() -> tuple[np.ndarray, np.ndarray]:
    """Canned quad X, wanted Fz 0.2 (downward: a negative throttle), Qx 0.707."""
    return canned_w("quad_x"), np.array([[0.2, 0.707, 0.0, 0.0]])


def test_issue_example_at_ardupilots_default_hover() -> None:
    """MOT_THST_HOVER 0.35, ATC_THR_MIX_MAX 0.5: ArduPilot gives (0, 0, 0.35, 0.35)."""
    w, wanted = quad_x_example()
    a = strategy("ardupilot", w, 0.0, 1.0, hover_fz=-0.35)
    want = [0.0, 0.0, 0.35, 0.35]
    assert np.allclose(a.allocate_batch(wanted).commands[0], want, atol=1e-9)
    assert np.allclose(a.allocate(wanted[0]).commands, want, atol=1e-9)
    assert np.allclose(ardupilot_reference(w, wanted, 0.35)[0], want, atol=1e-9)


def test_issue_example_at_flightmix_default_hover_is_not_the_unclamped_mix() -> None:
    """At the default hover (mid-range) the throttle is 0, not -0.2: throttle_avg_max is 0.25,
    roll fits whole: (0, 0, 0.5, 0.5), where the unclamped mix gave (0, 0, 0.30, 0.30)."""
    w, wanted = quad_x_example()
    a = strategy("ardupilot", w, 0.0, 1.0)
    got = a.allocate_batch(wanted).commands[0]
    assert np.allclose(got, ardupilot_reference(w, wanted, 0.5)[0], atol=1e-9)
    assert np.allclose(got, [0.0, 0.0, 0.5, 0.5], atol=1e-3)  # the table's 0.7071 rounding
    assert not np.allclose(got, [0.0, 0.0, 0.30, 0.30], atol=0.05)
    assert a.allocate_batch(wanted).delivered[0, 1] == pytest.approx(0.707, rel=1e-3)


def grid(seed: int, n: int) -> np.ndarray:
    """Wanted Fz from 0.5 down (downward demands) to beyond full thrust, torques to beyond
    what fits, including yaw beyond ArduPilot's whole yaw input."""
    rng = np.random.default_rng(seed)
    return np.column_stack(
        [rng.uniform(-1.4, 0.5, n), rng.uniform(-0.9, 0.9, n), rng.uniform(-0.9, 0.9, n),
         rng.uniform(-4.0, 4.0, n)]
    )  # fmt: skip


@pytest.mark.parametrize("name", ["quad_x", "quad_plus", "hex_x", "octo_x"])
@pytest.mark.parametrize("hover", [0.35, 0.5])
def test_batch_and_loop_are_ardupilots_arithmetic(name: str, hover: float) -> None:
    w = canned_w(name)
    wanted = grid(21, 300)
    v = -np.linalg.pinv(w)[0, 0]
    a = strategy("ardupilot", w, 0.0, 1.0, hover_fz=-hover / v)
    ref = ardupilot_reference(w, wanted, hover)
    batch = a.allocate_batch(wanted).commands
    assert np.abs(batch - ref).max() <= 1e-9
    for k in range(0, wanted.shape[0], 5):
        assert np.abs(a.allocate(wanted[k]).commands - ref[k]).max() <= 1e-9
    # the grid does reach outside the domain: downward demands, beyond full thrust, big yaw
    assert (wanted[:, 0] > 0).sum() > 30 and (-wanted[:, 0] * v > 1).sum() > 30


def test_the_reference_catches_the_unclamped_throttle() -> None:
    """With the throttle clamp taken away (the old flightmix), downward demands differ from
    ArduPilot by far more than the tolerance: the comparison above has teeth."""
    w = canned_w("quad_x")
    wanted = grid(22, 200)
    a = strategy("ardupilot", w, 0.0, 1.0)
    a._t_min = -np.inf  # the old behaviour, for this test only
    err = np.abs(a.allocate_batch(wanted).commands - ardupilot_reference(w, wanted, 0.5))
    down = wanted[:, 0] > 0
    assert err[down].max() > 0.1
    assert err[~down].max() <= 1e-9


def test_downward_demand_is_throttle_zero() -> None:
    """Any Fz > 0 (and Fz = 0) gives the same commands as Fz = 0: no thrust below zero."""
    w = canned_w("hex_x")
    a = strategy("ardupilot", w, 0.0, 1.0)
    base = np.array([[0.0, 0.05, -0.03, 0.02]])
    rows = np.repeat(base, 4, axis=0)
    rows[:, 0] = [0.0, 0.1, 0.5, 3.0]
    out = a.allocate_batch(rows).commands
    assert np.allclose(out, out[0], atol=1e-12)
    for k in range(4):
        assert np.allclose(a.allocate(rows[k]).commands, out[0], atol=1e-12)


def test_idle_bounds_throttle_zero_is_idle() -> None:
    """Bounds [0.1, 1]: ArduPilot's throttle 0 is every motor at 0.1 (the idle); a downward
    demand with no torque leaves every motor there."""
    w = canned_w("quad_x")
    a = strategy("ardupilot", w, 0.1, 1.0)
    out = a.allocate_batch(np.array([[0.3, 0.0, 0.0, 0.0], [-2.0, 0.0, 0.0, 0.0]])).commands
    assert np.allclose(out[0], 0.1, atol=1e-12)
    assert np.allclose(out[1], 1.0, atol=1e-12)  # beyond full thrust: throttle 1
