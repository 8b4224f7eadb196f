"""Invariants the controller contract states (docs/firmware/controller.md §4-§11), for any input
(hypothesis, derandomised). Expected values are computed independently with numpy float32."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import numpy as np
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from flightmix import CommandRecord, FlightController, OffboardCommand, RCFrame

SETTINGS = settings(
    max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
F = np.float32
RATE, ANGLE, THROTTLE, PASSTHROUGH = 0, 1, 2, 3

f32s = st.floats(-10.0, 10.0, width=32, allow_subnormal=False)
gains = st.floats(0.0, 5.0, width=32, allow_subnormal=False)
diffs_us = st.integers(0, 20_000)


def _fc(params: dict[str, float | int]) -> FlightController:
    fc = FlightController(params, loop_order="corpus", state_machine=False)
    fc.step(1_000_000)  # the first IMU sample: no cycle
    return fc


def _cmd(types: list[int], values: list[float]) -> CommandRecord:
    return CommandRecord((True,) * 10, tuple(types), tuple(values))


def _dt(diff_us: int) -> np.float32:
    return F(F(diff_us) * F(1e-6))


step_st = st.tuples(st.booleans(), st.floats(0.0, 1.0, width=32), diffs_us, f32s, f32s)


@SETTINGS
@given(ki=st.floats(0.25, 3.0, width=32), steps=st.lists(step_st, min_size=1, max_size=25))
@example(ki=1.0, steps=[(True, 0.5, 2000, 1.0, 0.0), (False, 0.5, 2000, 1.0, 0.0)] * 3)
def test_integrator_never_resets(ki: float, steps: list[tuple[bool, float, int, float, float]]):
    """The integrator moves only on cycles that integrate (armed, throttle > 0.1f, dt < 0.01 s)
    and otherwise keeps its value: disarm, low throttle and long steps never clear it."""
    fc = _fc({"PID_ROLL_RATE_I": ki})
    t = 1_000_000
    integ = F(0.0)
    for armed, thr, diff, cmd, p in steps:
        t += diff
        fc.set_flags(armed=armed)
        fc.inject_command(
            _cmd([THROTTLE] * 3 + [RATE, RATE, RATE] + [3] * 4, [0, 0, thr, cmd] + [0] * 6)
        )
        fc.step(t, state=(0.0, 0.0, p, 0.0, 0.0))
        dt = _dt(diff)
        if armed and F(thr) > F(0.1) and float(dt) < 0.01:
            integ = F(integ + F(F(F(cmd) - F(p)) * dt))
        got = fc.pid_state()["roll_rate"][0]
        assert got == float(integ)


@SETTINGS
@given(steps=st.lists(st.tuples(diffs_us, f32s, f32s, st.booleans()), min_size=1, max_size=20))
def test_rate_yaw_with_zero_gains_passes_nothing(steps: list[tuple[int, float, float, bool]]):
    fc = _fc({"PID_YAW_RATE_P": 0.0, "PID_YAW_RATE_I": 0.0, "PID_YAW_RATE_D": 0.0})
    t = 1_000_000
    for diff, cmd, r, armed in steps:
        t += diff
        fc.set_flags(armed=armed)
        fc.inject_command(
            _cmd([2, 2, 2, 0, 0, RATE, 3, 3, 3, 3], [0, 0, 0.9, 0, 0, cmd, 0, 0, 0, 0])
        )
        out = fc.step(t, state=(0.0, 0.0, 0.0, 0.0, r))
        assert out.u[5] == 0.0


@SETTINGS
@given(
    yaw_type=st.sampled_from([ANGLE, THROTTLE, PASSTHROUGH]),
    value=f32s,
    eq=st.floats(-1.0, 1.0, width=32),
    r=f32s,
)
def test_yaw_other_than_rate_is_a_raw_torque_plus_eq(
    yaw_type: int, value: float, eq: float, r: float
):
    fc = _fc({"Z_EQ_TORQUE": eq, "PID_YAW_RATE_D": 0.5})
    fc.inject_command(_cmd([2, 2, 2, 0, 0, yaw_type, 3, 3, 3, 3], [0] * 5 + [value] + [0] * 4))
    out = fc.step(1_002_000, state=(0.0, 0.0, 0.0, 0.0, r))
    assert out.u[5] == float(F(F(value) + F(eq)))


@SETTINGS
@given(
    kind=st.sampled_from([THROTTLE, PASSTHROUGH, RATE]),
    values=st.lists(st.floats(-2.0, 2.0, width=32), min_size=3, max_size=3),
    max_thr=st.floats(0.0625, 1.0, width=32),
    use_motor=st.booleans(),
)
def test_force_channels(kind: int, values: list[float], max_thr: float, use_motor: bool):
    """THROTTLE forces scale by RC_MAX_THR (and max_thrust), z negated; other types pass
    unchanged; nothing saturates."""
    fc = _fc({"RC_MAX_THR": max_thr, "USE_MOTOR_PARAM": int(use_motor)})
    fc.inject_command(_cmd([kind] * 3 + [3] * 7, [*values] + [0.0] * 7))
    out = fc.step(1_002_000)
    for i in range(3):
        v = F(values[i])
        if kind == THROTTLE:
            want = F((-v if i == 2 else v) * F(max_thr))
            if use_motor:
                want = F(want * F(fc.max_thrust))
        else:
            want = v
        assert out.u[i] == float(want)


@SETTINGS
@given(cmd=f32s, p=f32s, kp=gains, eq=st.floats(-1.0, 1.0, width=32), diff=diffs_us)
def test_rate_p_only_is_one_product(cmd: float, p: float, kp: float, eq: float, diff: int):
    fc = _fc({"PID_ROLL_RATE_P": kp, "X_EQ_TORQUE": eq})
    fc.set_flags(armed=True)
    fc.inject_command(_cmd([2, 2, 2, RATE, 3, 3, 3, 3, 3, 3], [0, 0, 0.5, cmd] + [0] * 6))
    out = fc.step(1_000_000 + diff, state=(0.0, 0.0, p, 0.0, 0.0))
    assert out.u[3] == float(F(F(F(F(cmd) - F(p)) * F(kp)) + F(eq)))


pulses_st = st.lists(st.integers(500, 2500), min_size=6, max_size=8)


@SETTINGS
@given(first=pulses_st, second=pulses_st)
@example(first=[1500] * 6, second=[2251, 1500, 1500, 1500, 1500, 1500])
@example(first=[1500] * 6, second=[749, 1500, 1500, 1500, 1500, 1500])
def test_rc_normalisation_and_lost_frames(first: list[int], second: list[int]):
    """Sticks are f32(2 (n - 1/2)) of n = f32((pulse - 1000) / 1000), unclamped; a frame with a
    channel (of RC_NUM_CHN = 6) outside 750..2250 us is lost and leaves the sticks alone."""
    fc = _fc({})
    before = fc.sticks
    for pulses in (first, second):
        out = fc.step(1_100_000, rc=RCFrame(pulses_us=tuple(pulses)))
        lost = any(not 750 <= us <= 2250 for us in pulses[:6])
        if lost:
            assert out.rc_events == ("RC_LOST",)
            assert fc.sticks == before
        else:
            assert out.rc_events[0] == "RC_FOUND"
            n = [F((us - 1000.0) / 1000.0) for us in pulses]
            sticks = [float(F(2.0 * (float(n[c]) - 0.5))) for c in (0, 1, 3)]
            want = (*sticks, float(n[2]))
            assert fc.sticks == want
        before = fc.sticks


@SETTINGS
@given(
    u=st.lists(st.floats(0.0, 1.0, width=32), min_size=10, max_size=10),
    mode=st.sampled_from([0, 1, 2]),
)
def test_offboard_takes_effect_only_at_the_next_good_rc_frame(u: list[float], mode: int):
    fc = FlightController({"TAKE_MIN_THR": 0}, loop_order="corpus", state_machine=False)
    fc.step(2_000_000, rc=RCFrame.centred())  # past the start-up override window
    before = fc.combined
    fc.step(2_010_000, offboard=OffboardCommand(mode, tuple(u)))
    assert fc.combined == before
    fc.step(2_020_000, rc=RCFrame(pulses_us=(1500, 1500, 1000, 1500, 1000, 1000), lost=True))
    assert fc.combined == before  # a lost frame freezes the command
    fc.step(2_030_000, rc=RCFrame.centred())
    assert fc.combined.values[3:6] == tuple(float(F(x)) for x in u[3:6])
    assert fc.combined.values[6:] == tuple(float(F(x)) for x in u[6:])


def test_the_pure_python_kernel_gives_the_same_bits() -> None:
    """Without numba (FLIGHTMIX_NO_JIT=1) the same code on numpy float32 scalars reproduces the
    whole corpus too."""
    data = pathlib.Path(__file__).parents[1] / "data" / "controller_examples.jsonl"
    code = (
        "import json, sys\n"
        "from flightmix.firmware import _controller_kernel as ck\n"
        "from flightmix.firmware._corpus import read_cases, run_case, jsonable, differences\n"
        "from flightmix.jit import HAVE_JIT\n"
        "assert not HAVE_JIT\n"
        "bad = 0\n"
        f"for c in read_cases(open({str(data)!r}), 'x'):\n"
        "    out = json.loads(json.dumps(jsonable(run_case(c))))\n"
        "    bad += bool(differences(list(c.expected), out))\n"
        "print(bad)\n"
    )
    env = {**os.environ, "FLIGHTMIX_NO_JIT": "1"}
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    )
    assert res.stdout.strip() == "0"
