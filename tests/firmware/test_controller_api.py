"""The FlightController API (arming, loop order, inputs) and ``flightmix control``'s bad input."""

from __future__ import annotations

import json
import math
import pathlib

import pytest

import flightmix
from flightmix import (
    CommandRecord,
    FlightController,
    OffboardCommand,
    RCFrame,
    StateEstimate,
    cli,
)
from flightmix.errors import ArmingError, ControllerInputError, FlightmixError, ParamError
from flightmix.firmware._controller import max_thrust
from flightmix.firmware._flight_controller import ERROR_INVALID_FAILSAFE

DATA = pathlib.Path(__file__).parents[1] / "data" / "controller_examples.jsonl"


def test_exported() -> None:
    for name in ("FlightController", "StepOutput", "RCFrame", "OffboardCommand", "StateEstimate"):
        assert name in flightmix.__all__
    assert issubclass(ArmingError, FlightmixError)
    assert issubclass(ControllerInputError, ValueError)


def test_default_failsafe_throttle_refuses_to_arm() -> None:
    fc = FlightController()
    assert fc.errors == ERROR_INVALID_FAILSAFE
    with pytest.raises(ArmingError, match=r"error 0x80 set \(INVALID_FAILSAFE"):
        fc.arm()
    assert not fc.armed
    fc.set_params({"FAILSAFE_THR": 0.0})
    assert fc.errors == 0
    fc.arm()
    assert fc.armed


def _gesture(fc: FlightController, t0_ms: int, yaw_us: int, frames: int) -> list[str]:
    events: list[str] = []
    for k in range(frames):
        pulses = (1500, 1500, 1000, yaw_us, 1000, 1000)
        out = fc.step((t0_ms + 20 * k) * 1000, rc=RCFrame(pulses_us=pulses))
        events.extend(out.rc_events)
    return events


def test_stick_gesture_arms_through_the_state_machine_stand_in() -> None:
    fc = FlightController({"FAILSAFE_THR": 0.0})
    events = _gesture(fc, 100, 2000, 60)  # throttle low, yaw right, 1.2 s
    assert "REQUEST_ARM" in events and fc.armed
    _gesture(fc, 2000, 1000, 60)  # yaw left: disarm
    assert not fc.armed


def test_stick_gesture_is_refused_with_default_failsafe_throttle() -> None:
    fc = FlightController()
    events = _gesture(fc, 100, 2000, 60)
    assert "REQUEST_ARM" in events
    assert not fc.armed
    assert fc.refusal is not None and "0x80" in fc.refusal


def test_rc_lost_while_armed_enters_failsafe_and_found_leaves_it() -> None:
    fc = FlightController({"FAILSAFE_THR": 0.3})
    fc.arm()
    fc.step(1_000_000, rc=RCFrame.centred())
    out = fc.step(1_020_000, rc=RCFrame(pulses_us=(1500,) * 6, lost=True))
    assert out.rc_events == ("RC_LOST",) and out.failsafe
    assert fc.combined.values[2] == pytest.approx(0.3)  # the failsafe template's throttle
    out = fc.step(1_040_000, rc=RCFrame.centred())
    assert not out.failsafe


def _hover_setup(loop_order: str) -> list[flightmix.StepOutput]:
    fc = FlightController(
        {"FAILSAFE_THR": 0.0, "TAKE_MIN_THR": 0},
        loop_order=loop_order,  # type: ignore[arg-type]
    )
    fc.arm()
    off = OffboardCommand(2, (0, 0, 0.5, 0, 0, 0, 0, 0, 0, 0))
    rc = RCFrame.centred()
    state = StateEstimate()
    outs = [fc.step(2_000_000, state=state, rc=rc)]  # first IMU sample: no cycle
    outs.append(fc.step(2_002_000, state=state, rc=rc, offboard=off))
    outs.append(fc.step(2_004_000, state=state, rc=rc))
    return outs


def test_firmware_loop_order_has_one_step_of_latency() -> None:
    fw = _hover_setup("firmware")
    corpus = _hover_setup("corpus")
    assert [o.ran for o in fw] == [False, True, True]
    # corpus order: the offboard throttle is in the output of the step that received it
    assert corpus[1].u[2] == pytest.approx(-0.35)
    # firmware order: one step later
    assert fw[1].u[2] == 0.0 and fw[2].u[2] == pytest.approx(-0.35)


def test_state_as_a_tuple_and_from_quaternion() -> None:
    half = math.sqrt(0.5)
    est = StateEstimate.from_quaternion(half, half, 0.0, 0.0, 0.1, 0.2, 0.3)
    assert est.roll == pytest.approx(math.pi / 2, abs=1e-6) and est.pitch == pytest.approx(0.0)
    fc = FlightController(loop_order="corpus")
    fc.step(1, state=(0.1, 0.2, 0.3, 0.4, 0.5))
    with pytest.raises(ControllerInputError, match="state: expected"):
        fc.step(2, state=(0.1, 0.2))


def test_bad_api_input() -> None:
    with pytest.raises(ParamError, match="NO_SUCH_PARAM"):
        FlightController({"NO_SUCH_PARAM": 1})
    with pytest.raises(ParamError, match="RC_ARM_CHN: expected an integer"):
        FlightController({"RC_ARM_CHN": 4.5})
    fc = FlightController()
    with pytest.raises(ControllerInputError, match="t_us"):
        fc.step(-5)
    with pytest.raises(ControllerInputError, match="rho"):
        fc.set_rho(math.nan)
    with pytest.raises(ControllerInputError, match="values: expected 10"):
        fc.inject_command(CommandRecord((True,) * 10, (3,) * 10, (0.0,) * 9))


def test_max_thrust_defaults_and_nan_resistance() -> None:
    fc = FlightController()
    assert fc.max_thrust == pytest.approx(292.278839, rel=1e-8)
    p = dict(fc.params)
    p["MOTOR_RESISTANCE"] = 0.0
    assert math.isnan(max_thrust(p, 1.2250000238418579))
    p["MOTOR_RESISTANCE"], p["NUM_MOTORS"] = 0.042, 0
    assert max_thrust(p, 1.2250000238418579) == 0.0


# -- flightmix control: bad input -----------------------------------------------------------------
GOOD_STEP = {"t_us": 1000}

BAD_LINES = [
    ("not json", "not valid JSON"),
    ('["a list"]', ": expected an object"),
    (json.dumps({"params": {}, "steps": []}), ": name: missing"),
    (json.dumps({"name": "x", "params": {}}), ": steps: missing"),
    (json.dumps({"name": "x", "steps": [], "bogus": 1}), ": bogus: unknown key"),
    (json.dumps({"name": "x", "params": {"NOPE": 1}, "steps": []}), "params.NOPE: the board has"),
    (
        json.dumps({"name": "x", "params": {"NUM_MOTORS": 2.5}, "steps": []}),
        "params.NUM_MOTORS: expected an integer",
    ),
    (json.dumps({"name": "x", "steps": [{"armed": True}]}), "steps[0].t_us: missing"),
    (json.dumps({"name": "x", "steps": [{"t_us": 1.5}]}), "steps[0].t_us: expected an integer"),
    (json.dumps({"name": "x", "steps": [{"t_us": -1}]}), "steps[0].t_us: expected a time >= 0"),
    (json.dumps({"name": "x", "steps": [{"t_us": 1, "armed": 1}]}), "steps[0].armed: expected"),
    (
        json.dumps({"name": "x", "steps": [GOOD_STEP, {"t_us": 2, "state": {"roll": "x"}}]}),
        "steps[1].state.roll: expected a number",
    ),
    (
        json.dumps({"name": "x", "steps": [{"t_us": 1, "rc": {"us": [1500] * 25}}]}),
        "steps[0].rc.us: expected at most 24",
    ),
    (
        json.dumps(
            {
                "name": "x",
                "steps": [
                    {"t_us": 1, "cmd": {"type": [5] * 10, "value": [0] * 10, "active": [True] * 10}}
                ],
            }
        ),
        "steps[0].cmd.type[0]: expected a channel type 0..3",
    ),
    (
        json.dumps({"name": "x", "steps": [{"t_us": 1, "offboard": {"mode": 1, "u": [0] * 9}}]}),
        "steps[0].offboard.u: expected 10 values, got 9",
    ),
    (json.dumps({"name": "x", "rho": -1, "steps": []}), "rho: expected a positive"),
    (json.dumps({"name": "x", "steps": [{"t_us": 1, "typo": 1}]}), "steps[0].typo: unknown key"),
]


@pytest.mark.parametrize(("line", "message"), BAD_LINES)
def test_malformed_cases_exit_2_with_line_and_key(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str], line: str, message: str
) -> None:
    cases = tmp_path / "cases.jsonl"
    good = json.dumps({"name": "ok", "params": {}, "steps": [GOOD_STEP]})
    cases.write_text(good + "\n\n" + line + "\n", "utf-8")
    out = tmp_path / "out.jsonl"
    assert cli.main(["control", "--input", str(cases), "--output", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("flightmix: error: ")
    assert "cases.jsonl:3: " in err
    assert message in err
    assert not out.exists()


def test_missing_input_and_overwrite(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out.jsonl"
    assert cli.main(["control", "--input", str(tmp_path / "nope"), "--output", str(out)]) == 2
    assert "cannot read" in capsys.readouterr().err
    out.write_text("keep me", "utf-8")
    assert cli.main(["control", "--input", str(DATA), "--output", str(out)]) == 2
    assert "exists; use --force" in capsys.readouterr().err
    assert out.read_text("utf-8") == "keep me"
    assert cli.main(["control", "--input", str(DATA), "--output", str(out), "--force"]) == 0
    assert len(out.read_text("utf-8").splitlines()) == 70


def test_unsupported_offboard_mode_is_discarded_not_an_error(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    case = {
        "name": "mode3",
        "params": {},
        "steps": [{"t_us": 1000, "offboard": {"mode": 3, "u": [0.5] * 10, "valid": [True] * 10}}],
    }
    cases = tmp_path / "c.jsonl"
    cases.write_text(json.dumps(case) + "\n", "utf-8")
    out = tmp_path / "o.jsonl"
    assert cli.main(["control", "--input", str(cases), "--output", str(out)]) == 0
    rec = json.loads(out.read_text("utf-8"))["outputs"][0]
    assert rec["offboard_active"] is False
