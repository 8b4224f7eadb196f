"""``flightmix design`` on the command line."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flightmix.cli import main
from flightmix.params import load_params

SAVED = Path(__file__).resolve().parents[1] / "data" / "example-saved-params-vtail.yaml"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_writes_the_complete_set(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    out_file = tmp_path / "params.yaml"
    code, out, err = run(capsys, "design", str(airframes_dir / "quad_x.yaml"), "-o", str(out_file))
    assert code == 0, err
    params = load_params(out_file)
    assert len(params) == 149 and params["PRIMARY_MIXER"] == 11
    assert f"wrote 149 parameters to {out_file}" in err
    assert "controllability: rank 4 of 6" in out
    assert "not controlled: Fx (forward force), Fy (sideways force)" in out
    assert "hover at 1.6 kg" in out and "torque authority at hover" in out
    # One flow mapping per line, as param_save_to_file writes.
    assert out_file.read_text().splitlines()[0].startswith("- {name: BATT_VOLT_MAX, type: 9,")


def test_refuses_to_overwrite_without_force(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    out_file = tmp_path / "params.yaml"
    out_file.write_text("keep me\n")
    airframe = str(airframes_dir / "quad_x.yaml")
    code, _, err = run(capsys, "design", airframe, "-o", str(out_file))
    assert code == 2
    assert err.strip() == f"flightmix: error: {out_file}: exists; use --force to overwrite"
    assert out_file.read_text() == "keep me\n"
    code, _, _ = run(capsys, "design", airframe, "-o", str(out_file), "--force")
    assert code == 0 and len(load_params(out_file)) == 149


def test_json_report(capsys: pytest.CaptureFixture[str], airframes_dir: Path) -> None:
    code, out, _ = run(capsys, "design", str(airframes_dir / "hex_tilted.yaml"), "--json")
    assert code == 0
    data = json.loads(out)
    assert data["form"] == "physical" and data["mixer"] == "primary"
    assert data["controllability"]["rank"] == 6
    assert data["controllability"]["uncontrolled"] == []
    assert len(data["matrix"]["values"]) == 10 and len(data["matrix"]["values"][0]) == 10
    assert data["matrix"]["rows"][:3] == ["Fx", "Fy", "Fz"]
    assert data["effectiveness"]["columns"] == [f"out{i}" for i in range(6)]
    assert data["hover"]["feasible"] is True
    assert (
        abs(-data["hover"]["wrench"][2] - data["hover"]["weight_n"])
        < 0.01 * data["hover"]["weight_n"]
    )
    assert set(data["torque_authority"]["axes"]) == {"Qx", "Qy", "Qz"}
    assert data["max_thrust"]["thrust_to_weight"] > 1
    assert data["output"] is None and data["parameter_count"] == 149


def test_merge(capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path) -> None:
    out_file = tmp_path / "board.yaml"
    code, _, err = run(
        capsys,
        "design",
        str(airframes_dir / "quad_plus.yaml"),
        "--normalised",
        "--merge",
        str(SAVED),
        "-o",
        str(out_file),
    )
    assert code == 0, err
    merged = load_params(out_file)
    saved = load_params(SAVED)
    assert set(merged) == set(saved)
    assert merged["PRIMARY_MIXER"] == 11 and merged["USE_MOTOR_PARAM"] == 0
    assert merged["RC_ARM_THRESHOLD"] == saved["RC_ARM_THRESHOLD"]
    assert f"(merged into {SAVED})" in err


def test_secondary_flag(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    out_file = tmp_path / "sec.yaml"
    code, out, err = run(
        capsys, "design", str(airframes_dir / "quad_x.yaml"), "--secondary", "-o", str(out_file)
    )
    assert code == 0
    p = load_params(out_file)
    assert p["SECONDARY_MIXER"] == 11 and "PRIMARY_MIXER" not in p and "SEC_MIXER_2_0" in p
    assert "custom secondary mixer" in out
    assert "flightmix: warning: secondary mixer" in err


def test_bad_airframe_is_one_line_exit_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(
        "mass_kg: 1\nbattery_max_v: 12\npropeller: {diameter_m: 0.2, ct: 0.1, cq: 0.005}\n"
        "motor: {resistance_ohm: 0.1, kv_rpm_per_v: 1000, no_load_current_a: 0.5}\n"
        "rotors:\n  - {output: 0, position_m: [0.2, 0, 0], spin: sideways}\n"
    )
    code, out, err = run(capsys, "design", str(path))
    assert code == 2 and out == ""
    assert err == (
        f"flightmix: error: {path}:6: rotors[0].spin: expected CCW or CW (seen from above), "
        "got 'sideways'\n"
    )


def test_warnings_go_to_stderr(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    path = tmp_path / "frame.yaml"
    source = Path(__file__).resolve().parents[2] / "examples" / "airframes"
    text = (source / "roscopter_multirotor_frame_config.yaml").read_text()
    path.write_text(text.replace("  - [0, 0, -1]\n", "  - [0, 0, -2]\n", 1))
    code, _, err = run(capsys, "design", str(path))
    assert code == 0
    assert "flightmix: warning:" in err and "motor_orientations[0]: not a unit vector" in err


def test_cannot_hover_exits_1(
    capsys: pytest.CaptureFixture[str], tmp_path: Path, airframes_dir: Path
) -> None:
    path = tmp_path / "heavy.yaml"
    path.write_text(
        (airframes_dir / "quad_x.yaml").read_text().replace("mass_kg: 1.6", "mass_kg: 20")
    )
    code, out, err = run(capsys, "design", str(path))
    assert code == 1
    assert "motors SATURATE" in out and "cannot hover at 20 kg" in err


def test_secondary_merged_over_a_primary_in_other_units_exits_2(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    primary = tmp_path / "primary.yaml"
    code, _, err = run(
        capsys, "design", str(airframes_dir / "hex_x.yaml"), "--normalised", "-o", str(primary)
    )
    assert code == 0, err
    out_file = tmp_path / "merged.yaml"
    code, _, err = run(
        capsys,
        "design",
        str(airframes_dir / "quad_x.yaml"),
        "--secondary",
        "--merge",
        str(primary),
        "-o",
        str(out_file),
    )
    assert code == 2 and "the saved custom primary" in err and "with --normalised" in err
    assert not out_file.exists()


def test_merge_into_an_empty_file_warns(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path, tmp_path: Path
) -> None:
    empty = tmp_path / "empty.yaml"
    empty.write_text("[]\n", encoding="utf-8")  # a list of no parameters
    code, _, err = run(capsys, "design", str(airframes_dir / "quad_x.yaml"), "--merge", str(empty))
    assert code == 0
    assert f"warning: {empty}: holds no saved parameters" in err
    blank = tmp_path / "blank.yaml"
    blank.write_text("  \n", encoding="utf-8")  # an empty file is bad input, nothing written
    code, _, err = run(capsys, "design", str(airframes_dir / "quad_x.yaml"), "--merge", str(blank))
    assert code == 2 and "the file is empty" in err and len(err.splitlines()) == 1


def test_a_physical_fixed_wing_says_what_the_multirotor_path_does(
    capsys: pytest.CaptureFixture[str], airframes_dir: Path
) -> None:
    code, _, err = run(capsys, "design", str(airframes_dir / "fixedwing_aetr.yaml"))
    assert code == 0
    (said,) = [w for w in err.splitlines() if "FIXED_WING = 0" in w]
    assert "angle/rate setpoints for the multirotor PID loops" in said
    assert "not passed through" in said and "--normalised" in said
