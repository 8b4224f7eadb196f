"""``flightmix design --failed I``: the degraded design's own report, its verdict, and the check
of its file (``flightmix check --failed I --give-up Qz``) that still finds a wrong mixer."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import design_mixer
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._constants import GRAVITY
from flightmix.params import load_params, save_params

ROWS = range(6)


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def matrix_of(path: Path) -> np.ndarray:
    p = load_params(path)
    return np.array([[p.float_value(f"PRI_MIXER_{a}_{b}") for b in range(10)] for a in ROWS])


def test_hex_failed_motor_is_refused_and_names_the_give_up_that_works(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    out = tmp_path / "x.yaml"
    code, text, err = run(capsys, "design", str(airframes_dir / "hex_x.yaml"), "--failed", "0",
                          "-o", str(out))  # fmt: skip
    assert code == 1 and not out.exists() and text == ""
    error = next(line for line in err.splitlines() if line.startswith("flightmix: error:"))
    # the verdict is taken at the hover thrust of the airframe's mass (2.6 kg), not half thrust
    assert "rotor0 (out 0) failed" in error and "not controllable" in error
    assert f"Fz = {-2.6 * GRAVITY:.4g} N" in error and "hover ACAI -0.0159" in error
    assert "--give-up Qz would work" in error
    assert "nothing written" in err and "Traceback" not in err


def test_hex_failed_motor_with_give_up_reports_the_degraded_design(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    airframe = str(airframes_dir / "hex_x.yaml")
    out = tmp_path / "spin.yaml"
    code, text, err = run(capsys, "design", airframe, "--failed", "0", "--give-up", "Qz",
                          "--json", "-o", str(out))  # fmt: skip
    assert code == 0, err
    report = json.loads(text)
    written = matrix_of(out)
    # the report is the file's: its matrix, output types, hover and authority
    assert np.array_equal(np.array(report["matrix"]["values"])[:6], written)
    assert report["matrix"]["output_types"][0] == "aux"
    assert load_params(out)["PRI_MIXER_OUT_0"] == 0 and load_params(out)["NUM_MOTORS"] == 5
    assert not np.any(written[:, 0]) and not np.any(written[5])  # out0 dead, yaw given up
    assert report["degraded"]["failed"] == [{"label": "rotor0", "output": 0}]
    assert [a["label"] for a in report["actuators"]] == [f"rotor{i}" for i in range(1, 6)]
    hover = report["hover"]
    assert hover["feasible"] and sum(hover["thrust_n"]) == pytest.approx(2.6 * GRAVITY, rel=1e-4)
    assert max(hover["thrust_n"]) > 1.5 * min(hover["thrust_n"])  # not the intact even split
    axes = report["torque_authority"]["axes"]
    assert axes["Qz"]["negative_nm"] is None  # given up
    intact = json.loads(run(capsys, "design", airframe, "--json")[1])["torque_authority"]["axes"]
    assert axes["Qx"]["positive_nm"] != pytest.approx(intact["Qx"]["positive_nm"], rel=0.01)
    assert report["redesign"]["hover_fz"] == pytest.approx(-2.6 * GRAVITY, rel=1e-6)
    assert report["controllability"]["identity_error"] < 1e-6  # on the axes kept
    assert not [w for w in report["warnings"] if w.startswith("check:")]
    # the text report says what it is
    code, text, err = run(capsys, "design", airframe, "--failed", "0", "--give-up", "Qz")
    assert "degraded design: rotor0 (out 0) failed" in text
    assert "rotor0     out0 FAILED" in text and "given up (--give-up Qz)" in text
    assert "report above is the pseudo-inverse" not in text
    assert "--failed 0 --give-up Qz" not in err  # nothing written: no check advice
    # declared, check finds nothing wrong; undeclared, the dead rotor and the yaw are errors
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "0",
                         "--give-up", "Qz")  # fmt: skip
    assert code == 0 and "0 errors, 0 warnings" in shown
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe)
    assert code == 1 and "airframe-output" in shown and "axis-no-authority" in shown
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "0")
    assert code == 1 and "axis-no-authority" in shown  # yaw is gone: --give-up not declared


def test_quad_with_a_failed_motor_is_refused_even_giving_up_yaw(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    out = tmp_path / "q.yaml"
    airframe = str(airframes_dir / "quad_x.yaml")
    code, _, err = run(capsys, "design", airframe, "--failed", "0", "-o", str(out))
    assert code == 1 and not out.exists()
    assert "3 rotors left cannot control" in err and "no --give-up option helps" in err
    code, text, err = run(capsys, "design", airframe, "--failed", "2", "--give-up", "Qz",
                          "--json", "-o", str(out))  # fmt: skip
    assert code == 1 and not out.exists() and "rotor2 (out 2) failed" in err
    refused = json.loads(text)
    assert refused["output"] is None and "not controllable" in refused["refused"]


def test_octo_failed_motor_pinv_and_max_authority(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    airframe = str(airframes_dir / "octo_x.yaml")
    for inverse in ("pinv", "max-authority"):
        out = tmp_path / f"octo-{inverse}.yaml"
        code, text, err = run(capsys, "design", airframe, "--failed", "0", "--inverse", inverse,
                              "--json", "-o", str(out))  # fmt: skip
        assert code == 0, err
        report = json.loads(text)
        written = matrix_of(out)
        assert np.array_equal(np.array(report["matrix"]["values"])[:6], written)
        # no float noise: every entry is 0 or a real gain of its row
        for row in written[2:6]:
            small = row[(row != 0) & (np.abs(row) < 1e-6 * np.abs(row).max())]
            assert small.size == 0, small
        assert report["redesign"]["hover_fz"] == pytest.approx(-8.0 * GRAVITY, rel=1e-6)
        assert report["redesign"]["acai"] > 0
        assert report["degraded"]["inverse"] == inverse
        code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "0")
        assert code == 0 and "0 errors, 0 warnings" in shown, shown
    # the verdict at the mass, for --inverse alone too
    code, text, err = run(capsys, "design", airframe, "--inverse", "max-authority")
    assert code == 0 and f"Fz = {-8.0 * GRAVITY:.4g} N" in text
    assert "redesigned mixer: max-authority inverse" in text


def test_declared_check_still_finds_a_wrong_mixer(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    airframe = str(airframes_dir / "octo_x.yaml")
    good = tmp_path / "good.yaml"
    assert run(capsys, "design", airframe, "--failed", "0", "-o", str(good))[0] == 0
    p = load_params(good)
    # outputs 1 and 2 swapped in the matrix (motors plugged the wrong way round)
    swap = {f"PRI_MIXER_{a}_{b}": p.float_value(f"PRI_MIXER_{a}_{c}")
            for a in ROWS for b, c in ((1, 2), (2, 1))}  # fmt: skip
    swapped = tmp_path / "swapped.yaml"
    save_params(p.updated(swap), swapped)
    code, shown, _ = run(capsys, "check", str(swapped), "--airframe", airframe, "--failed", "0")
    assert code == 1 and "error" in shown
    # the roll row negated
    flipped = tmp_path / "flipped.yaml"
    save_params(p.updated({f"PRI_MIXER_3_{b}": -p.float_value(f"PRI_MIXER_3_{b}")
                           for b in range(10)}), flipped)  # fmt: skip
    code, shown, _ = run(capsys, "check", str(flipped), "--airframe", airframe, "--failed", "0")
    assert code == 1 and "airframe-roll-sign" in shown
    # the intact mixer still drives the failed output
    intact = tmp_path / "intact.yaml"
    assert run(capsys, "design", airframe, "-o", str(intact))[0] == 0
    code, shown, _ = run(capsys, "check", str(intact), "--airframe", airframe, "--failed", "0")
    assert code == 1 and "airframe-output" in shown and "nothing on output 0" in shown
    # and the degraded file, undeclared, has an undriven rotor
    code, shown, _ = run(capsys, "check", str(good), "--airframe", airframe)
    assert code == 1 and "airframe-output" in shown and "output 0" in shown


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--failed", "0"], "give --airframe FILE"),
        (["--failed", "0", "--airframe", "hex_x"], "is a layout name"),
        (["--failed", "9", "--airframe", "{hex}"], "no rotor on output 9"),
        (["--failed", "x", "--airframe", "{hex}"], "expected output numbers"),
    ],
)
def test_check_failed_bad_input(
    capsys: pytest.CaptureFixture[str],
    airframes_dir: Path,
    tmp_path: Path,
    argv: list[str],
    message: str,
) -> None:
    params = tmp_path / "p.yaml"
    save_params(design_mixer(load_airframe(airframes_dir / "quad_x.yaml")).params, params)
    hexa = str(airframes_dir / "hex_x.yaml")
    code = main(["check", str(params), *(a.replace("{hex}", hexa) for a in argv)])
    err = capsys.readouterr().err
    assert code == 2 and message in err and len(err.strip().splitlines()) == 1


def test_normalised_degraded_design_checks_clean(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    airframe = str(airframes_dir / "hex_x.yaml")
    out = tmp_path / "n.yaml"
    code, text, err = run(capsys, "design", airframe, "--failed", "3", "--give-up", "Qz",
                          "--normalised", "-o", str(out))  # fmt: skip
    assert code == 0, err
    assert "(normalised)" in text and "rotor3 (out 3) failed" in text
    assert load_params(out)["USE_MOTOR_PARAM"] == 0
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "3",
                         "--give-up", "Qz")  # fmt: skip
    assert code == 0 and "0 errors, 0 warnings" in shown, shown


def test_y6_failed_motor_has_no_float_noise_and_its_yaw_balance_is_verified(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    airframe = str(airframes_dir / "y6.yaml")
    out = tmp_path / "y6.yaml"
    code, _, err = run(capsys, "design", airframe, "--failed", "0", "-o", str(out))
    assert code == 0, err
    written = matrix_of(out)
    for row in written[2:6]:  # the pseudo-inverse leaves 2e-16 of the row here: written as 0
        assert not np.any((row != 0) & (np.abs(row) < 1e-6 * np.abs(row).max()))
    assert "check: " not in err  # design's own check of its file, declared
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "0")
    # the yaw row's signs are not the spins of a degraded mixer; the airframe's spins balance
    assert code == 0 and "0 errors, 0 warnings" in shown
    assert "info  yaw-not-cancelled" in shown and "balance within" in shown


def test_a_real_yaw_imbalance_stays_a_warning(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    # normalised form: the rotors hover at different throttles, and drag goes with speed
    # squared, so the degraded octo's drag torques do not balance (about 10 %): still warned
    airframe = str(airframes_dir / "octo_x.yaml")
    out = tmp_path / "n.yaml"
    code, _, err = run(capsys, "design", airframe, "--failed", "3", "--normalised", "-o", str(out))
    assert code == 0 and "check: warning yaw-not-cancelled" in err
    code, shown, _ = run(capsys, "check", str(out), "--airframe", airframe, "--failed", "3")
    assert "warning  yaw-not-cancelled" in shown
