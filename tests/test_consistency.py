"""Every file flightmix writes passes its own check (issue 13, item 1): no error and no warning
from ``flightmix check`` (info lines are fine), with and without ``--airframe``."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from flightmix.check import check_file
from flightmix.check._findings import Severity
from flightmix.cli import main
from flightmix.firmware._canned import CANNED_NAMES, LAYOUTS, canned_mixer
from flightmix.params import load_params

#: Every canned mixer a board can fly (esc_calibration is a procedure, not a vehicle).
FLYING = [n for n in CANNED_NAMES if n != "esc_calibration"]


def _params(tmp_path: Path, *argv: str) -> tuple[Path, str]:
    out = tmp_path / "board.yaml"
    code = main(["params", *argv, "-o", str(out)])
    assert code == 0
    return out, ""


def _problems(path: Path, airframe: str | None) -> list[str]:
    report = check_file(path, airframe=airframe)
    return [f"{f.rule}: {f.text()}" for f in report.findings if f.severity != Severity.INFO]


@pytest.mark.parametrize("name", FLYING)
def test_params_of_every_canned_mixer_passes_check(name: str, tmp_path: Path) -> None:
    path, _ = _params(tmp_path, "--mixer", name)
    params = load_params(path)
    assert params["USE_MOTOR_PARAM"] == 0
    assert 0.0 <= float(params["FAILSAFE_THR"]) <= 1.0
    assert _problems(path, None) == []
    if name in LAYOUTS:
        assert _problems(path, name) == []


@pytest.mark.parametrize("secondary", FLYING)
def test_params_with_every_canned_secondary_passes_check(secondary: str, tmp_path: Path) -> None:
    # The secondary under a primary with the same outputs (the header is the primary's).
    table = canned_mixer(secondary)
    primary = next(n for n in FLYING if canned_mixer(n).output_types == table.output_types)
    path, _ = _params(tmp_path, "--mixer", primary, "--secondary", secondary)
    assert _problems(path, None) == []
    if primary in LAYOUTS:
        assert _problems(path, primary) == []


def test_params_prints_how_to_load_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["params", "--mixer", "hex_x", "-o", "hex.yaml"]) == 0
    err = capsys.readouterr().err
    absolute = os.path.join(str(tmp_path), "hex.yaml")
    assert (
        "ros2 service call /param_load_from_file rosflight_msgs/srv/ParamFile "
        f'"{{filename: {absolute}}}"'
    ) in err
    assert "ros2 service call /param_write std_srvs/srv/Trigger" in err


def test_a_failsafe_throttle_can_be_set(tmp_path: Path) -> None:
    path, _ = _params(tmp_path, "--mixer", "quad_x", "--set", "FAILSAFE_THR=0.42")
    assert load_params(path)["FAILSAFE_THR"] == pytest.approx(0.42)


# -- design (issue 13, item 1) -----------------------------------------------------------------
AIRFRAMES = sorted(Path(__file__).resolve().parents[1].glob("examples/airframes/*.yaml"))
DATA = Path(__file__).resolve().parent / "data"
SAVED = [
    None,
    DATA / "example-saved-params-vtail.yaml",
    AIRFRAMES[0].parents[1] / "params/quad_x.yaml",
]


@pytest.mark.parametrize("saved", SAVED, ids=["alone", "merge-vtail", "merge-quad_x"])
@pytest.mark.parametrize("form", ["physical", "normalised"])
@pytest.mark.parametrize("airframe", AIRFRAMES, ids=[p.stem for p in AIRFRAMES])
def test_design_of_every_example_airframe_passes_check(
    airframe: Path, form: str, saved: Path | None, tmp_path: Path
) -> None:
    out = tmp_path / "board.yaml"
    argv = ["design", str(airframe), "-o", str(out)]
    argv += ["--normalised"] if form == "normalised" else []
    argv += ["--merge", str(saved)] if saved is not None else []
    assert main(argv) == 0
    params = load_params(out)
    assert params["USE_MOTOR_PARAM"] == (0 if form == "normalised" else 1)
    assert 0.0 <= float(params["FAILSAFE_THR"]) <= 1.0
    assert _problems(out, None) == []
    assert _problems(out, str(airframe)) == []


def test_design_writes_the_default_failsafe_throttle_and_takes_set(tmp_path: Path) -> None:
    from flightmix.firmware._selection import DEFAULT_FAILSAFE_THROTTLE

    af = str(AIRFRAMES[0].parent / "quad_x.yaml")
    out = tmp_path / "a.yaml"
    assert main(["design", af, "-o", str(out)]) == 0
    written = float(load_params(out)["FAILSAFE_THR"])
    assert 0.0 < written < 1.0 and written != pytest.approx(DEFAULT_FAILSAFE_THROTTLE)
    out2 = tmp_path / "b.yaml"
    assert main(["design", af, "-o", str(out2), "--set", "FAILSAFE_THR=0.42"]) == 0
    assert load_params(out2)["FAILSAFE_THR"] == pytest.approx(0.42)


def test_design_keeps_a_valid_saved_failsafe_throttle(tmp_path: Path) -> None:
    saved = tmp_path / "saved.yaml"
    argv = ["params", "--mixer", "quad_x", "--set", "FAILSAFE_THR=0.4", "-o", str(saved)]
    assert main(argv) == 0
    out = tmp_path / "b.yaml"
    af = str(AIRFRAMES[0].parent / "quad_x.yaml")
    assert main(["design", af, "--normalised", "--merge", str(saved), "-o", str(out)]) == 0
    assert load_params(out)["FAILSAFE_THR"] == pytest.approx(0.4)
    # one that would drop this vehicle on RC loss (under half its hover throttle) is replaced
    low = tmp_path / "low.yaml"
    assert main(["params", "--mixer", "quad_x", "--set", "FAILSAFE_THR=0.1", "-o", str(low)]) == 0
    out2 = tmp_path / "c.yaml"
    assert main(["design", af, "--normalised", "--merge", str(low), "-o", str(out2)]) == 0
    written = float(load_params(out2)["FAILSAFE_THR"])
    assert written > 0.2 and _problems(out2, af) == []


def test_design_prints_how_to_load_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    af = str(AIRFRAMES[0].parent / "hex_x.yaml")
    assert main(["design", af, "-o", "hex.yaml"]) == 0
    err = capsys.readouterr().err
    absolute = os.path.join(str(tmp_path), "hex.yaml")
    assert f'"{{filename: {absolute}}}"' in err
    assert "ros2 service call /param_write std_srvs/srv/Trigger" in err


def test_design_refuses_a_layout_the_board_cannot_drive(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # The quadplane's pusher is on output 8; the Pixracer Pro has outputs 0..7.
    af = str(AIRFRAMES[0].parent / "quadplane.yaml")
    out = tmp_path / "qp.yaml"
    assert main(["design", af, "--board", "pixracer-pro", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "move out8 (motor)" in err
    assert not out.exists()


def test_design_refuses_a_motor_and_a_servo_on_one_timer(tmp_path: Path) -> None:
    from flightmix.design._design import DesignError, design_mixer
    from flightmix.formats._flightmix_file import load_airframe

    text = (AIRFRAMES[0].parent / "quadplane.yaml").read_text()
    # the pusher onto output 7: on the Pixracer Pro it shares outputs 6, 7 with the rudder
    assert "output: 8" in text
    moved = tmp_path / "qp7.yaml"
    moved.write_text(text.replace("output: 8", "output: 7"))
    af = load_airframe(moved)
    with pytest.raises(DesignError, match=r"outputs 6, 7 share one PWM timer.*move out"):
        design_mixer(af, board="pixracer-pro")
    with pytest.raises(DesignError, match=r"outputs 4-7 share one PWM timer.*move out7 \(motor"):
        design_mixer(af, board="varmint")
