"""``flightmix mix`` says when a command or option is likely not the one meant (issue 20, item 7):
Fz > 0 on a multirotor, a throttle fraction given to a mixer in newtons, no mixer at all, a
``--battery`` far from BATT_VOLT_MAX (or one that does nothing), and 0 V."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flightmix.cli import main

ROOT = Path(__file__).resolve().parents[1]
QUAD = ROOT / "examples" / "airframes" / "quad_x.yaml"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def warnings_of(err: str) -> list[str]:
    return [line for line in err.splitlines() if line.startswith("flightmix: warning: ")]


@pytest.fixture(scope="module")
def newtons(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The parameter file ``flightmix design`` writes for the quad-x example (USE_MOTOR_PARAM =
    1: inputs in N; 1.6 kg, NUM_MOTORS x T_max = 84.7 N)."""
    path = tmp_path_factory.mktemp("design") / "quad.yaml"
    assert main(["design", str(QUAD), "-o", str(path)]) == 0
    return str(path)


def motors(out: str) -> list[float]:
    return [o["raw"] for o in json.loads(out)["outputs"][:4]]


# -- Fz > 0 on a multirotor --------------------------------------------------------------------
def test_positive_fz_on_a_canned_multirotor_is_named_downward(
    capsys: pytest.CaptureFixture[str],
) -> None:
    code, out, err = run(capsys, "mix", "--mixer", "quad_x", "--u", "0,0,0.5,0,0,0", "--json")
    assert code == 0
    (w,) = warnings_of(err)
    assert "Fz = +0.5 pushes down" in w and "NED" in w and "negative Fz" in w
    assert json.loads(out)["warnings"] == [w.removeprefix("flightmix: warning: ")]
    assert motors(out) == pytest.approx([0.1] * 4)  # the idle throttle: no thrust asked


def test_positive_fz_in_newtons_names_the_unit(
    capsys: pytest.CaptureFixture[str], newtons: str
) -> None:
    _, _, err = run(capsys, "mix", "--params", newtons, "--u", "0,0,15.7,0,0,0")
    (w,) = warnings_of(err)
    assert "Fz = +15.7 N pushes down" in w and "-m g" in w


@pytest.mark.parametrize(
    "argv",
    [
        ["--mixer", "quad_x", "--u", "0,0,-0.5,0,0,0"],
        ["--mixer", "fixedwing", "--u", "0.5,0,0.5,0,0,0"],  # Fz is not thrust there
        ["--mixer", "esc_calibration", "--u", "0,0,0.5,0,0,0"],  # +Fz is its input
    ],
)
def test_no_fz_warning_where_the_sign_is_right(
    capsys: pytest.CaptureFixture[str], argv: list[str]
) -> None:
    _, _, err = run(capsys, "mix", *argv)
    assert "pushes down" not in err


# -- a throttle fraction given to a mixer in newtons -------------------------------------------
def test_throttle_fraction_on_a_mixer_in_newtons(
    capsys: pytest.CaptureFixture[str], newtons: str
) -> None:
    code, out, err = run(capsys, "mix", "--params", newtons, "--u", "0,0,-0.5,0,0,0", "--json")
    assert code == 0
    (w,) = warnings_of(err)
    assert "this mixer is in N" in w and "Fz = -0.5 N is 0.59 %" in w
    assert "84.68 N" in w and "NUM_MOTORS = 4" in w
    assert w.removeprefix("flightmix: warning: ") in json.loads(out)["warnings"]
    assert max(motors(out)) < 0.15  # 0.5 N barely turns the motors: the warning is right


@pytest.mark.parametrize("fz", ["-15.69", "-3", "0"])
def test_newtons_that_are_newtons_pass(
    capsys: pytest.CaptureFixture[str], newtons: str, fz: str
) -> None:
    _, _, err = run(capsys, "mix", "--params", newtons, "--u", f"0,0,{fz},0,0,0")
    assert warnings_of(err) == []


def test_a_canned_mixer_takes_throttle_fractions(capsys: pytest.CaptureFixture[str]) -> None:
    _, _, err = run(capsys, "mix", "--mixer", "quad_x", "--u", "0,0,-0.02,0,0,0")
    assert warnings_of(err) == []


# -- no mixer ------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "argv", [["--u", "0,0,-0.5,0,0,0"], ["--input", "x.csv", "--output", "y.csv"]]
)
def test_no_mixer_is_refused(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    code, out, err = run(capsys, "mix", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "give --mixer or --params" in err


def test_a_mixer_set_by_name_is_enough(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "mix", "--set", "PRIMARY_MIXER=2", "--u", "0,0,-0.5,0,0,0")
    assert code == 0 and "give --mixer" not in err


# -- --battery -----------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("battery", "needle", "factor"),
    [("168", "10 x BATT_VOLT_MAX", 0.1), ("4.2", "25 % of BATT_VOLT_MAX", 4.0)],
)
def test_battery_far_from_full_says_what_it_does(
    capsys: pytest.CaptureFixture[str], newtons: str, battery: str, needle: str, factor: float
) -> None:
    u = "0,0,-5,0,0,0"  # a third of the hover thrust: 4 x the outputs stays below 1
    _, full, _ = run(capsys, "mix", "--params", newtons, "--u", u, "--json")
    code, out, err = run(capsys, "mix", "--params", newtons, "--u", u, "--battery", battery,
                         "--json")  # fmt: skip
    assert code == 0
    (w,) = warnings_of(err)
    assert f"--battery {battery} V is {needle}" in w
    assert f"the outputs are {factor:g} x those at BATT_VOLT_MAX" in w
    # ... and they are (above the idle floor, before saturation):
    assert motors(out) == pytest.approx([max(0.1, factor * r) for r in motors(full)], rel=1e-5)


def test_battery_near_full_is_quiet(capsys: pytest.CaptureFixture[str], newtons: str) -> None:
    _, _, err = run(capsys, "mix", "--params", newtons, "--u", "0,0,-15,0,0,0", "--battery", "14")
    assert warnings_of(err) == []


def test_battery_without_a_motor_model_does_nothing_and_says_so(
    capsys: pytest.CaptureFixture[str],
) -> None:
    argv = ["mix", "--mixer", "quad_x", "--u", "0,0,-0.5,0,0,0", "--json"]
    _, plain, _ = run(capsys, *argv)
    _, out, err = run(capsys, *argv, "--battery", "5")
    (w,) = warnings_of(err)
    assert "--battery 5 V has no effect" in w and "USE_MOTOR_PARAM = 0" in w
    assert motors(out) == motors(plain)


def test_battery_zero_message_matches_the_outputs(
    capsys: pytest.CaptureFixture[str], newtons: str
) -> None:
    argv = ["mix", "--params", newtons, "--u", "0,0,-15,0,0,0", "--battery", "0", "--json"]
    code, out, err = run(capsys, *argv)
    assert code == 1
    assert "the motors sit at 0, or at MOTOR_IDLE_THR" in err
    assert motors(out) == pytest.approx([0.1] * 4)  # MOTOR_IDLE_THR, armed
    code, out, _ = run(capsys, *argv, "--disarmed")
    assert code == 1 and motors(out) == [0.0] * 4


def test_batch_mode_reports_the_battery_in_its_summary(
    capsys: pytest.CaptureFixture[str], newtons: str, tmp_path: Path
) -> None:
    commands = tmp_path / "c.csv"
    commands.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-15,0,0,0\n")
    code, out, err = run(capsys, "mix", "--params", newtons, "--battery", "168", "--input",
                         str(commands), "--output", str(tmp_path / "o.csv"), "--json")  # fmt: skip
    assert code == 0
    summary = json.loads(out)
    assert any("10 x BATT_VOLT_MAX" in w for w in summary["warnings"])
    assert sum("10 x BATT_VOLT_MAX" in w for w in warnings_of(err)) == 1


# -- a whole log (--input) ----------------------------------------------------------------------
def test_a_log_with_downward_and_throttle_sized_rows_is_named(
    capsys: pytest.CaptureFixture[str], newtons: str, tmp_path: Path
) -> None:
    log = tmp_path / "cmds.csv"
    log.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-0.5,0,0,0\n0,0,0.3,0,0,0\n0,0,-15,0,0,0\n")
    out = tmp_path / "out.csv"
    code, _, err = run(capsys, "mix", "--params", newtons, "--input", str(log), "--output",
                     str(out))
    said = warnings_of(err)
    assert code == 0 and len(said) == 2
    assert "1 of 3 rows have Fz > 0" in said[0] and "NED" in said[0]
    assert "in N" in said[1] and "2 of 3 rows have 0 < |Fz| <= 1 N" in said[1]
    # --json carries them too
    out.unlink()
    code, stdout, _ = run(capsys, "mix", "--params", newtons, "--input", str(log), "--output",
                          str(out), "--json")  # fmt: skip
    summary = json.loads(stdout)
    assert any("rows have Fz > 0" in w for w in summary["warnings"])


def test_a_good_log_gets_no_slip_warning(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    # the canned quad in throttle units, Fz in -1..0: nothing to say
    log = tmp_path / "cmds.csv"
    log.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-0.5,0,0,0\n0,0,-0.7,0.1,0,0\n")
    code, _, err = run(capsys, "mix", "--mixer", "quad_x", "--input", str(log), "--output",
                       str(tmp_path / "o.csv"))  # fmt: skip
    assert code == 0 and warnings_of(err) == []
