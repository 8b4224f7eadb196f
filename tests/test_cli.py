"""The ``flightmix`` command line: contract shapes, batch mode against the firmware, errors."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.params import load_params, save_params
from flightmix.params._paramset import ParamSet

DATA = Path(__file__).parent / "data"
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = [
    json.loads(line) for line in (DATA / "firmware_examples.jsonl").read_text().splitlines()
]
TYPE_NAMES = {"AUX": "aux", "S": "servo", "M": "motor"}


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _config_params(cfg: dict[str, Any]) -> ParamSet:
    values = dict(cfg["params"])
    values["PRIMARY_MIXER"] = cfg["primary"]
    values["SECONDARY_MIXER"] = cfg["secondary"]
    return ParamSet.from_mapping(values)


@pytest.mark.parametrize("index", range(len(EXAMPLES)), ids=[c["note"] for c in EXAMPLES])
def test_batch_mode_reproduces_the_firmware(
    index: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    cfg = EXAMPLES[index]
    params_file = tmp_path / "params.yaml"
    save_params(_config_params(cfg), params_file)
    commands = tmp_path / "commands.csv"
    with commands.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(
            ["Fx", "Fy", "Fz", "Qx", "Qy", "Qz", "u6", "u7", "u8", "u9", "override", "armed"]
        )
        for case in cfg["cases"]:
            w.writerow([*case["u"], case["override"], int(case["armed"])])
    outputs = tmp_path / "outputs.csv"
    argv = ["mix", "--params", str(params_file), "--input", str(commands), "--output", str(outputs)]
    if cfg["battery"] is not None:
        argv += ["--battery", repr(cfg["battery"])]
    if cfg["rho"] is not None:
        argv += ["--rho", repr(cfg["rho"])]
    for aux in cfg["aux"]:
        argv += ["--aux", f"{aux['channel']}:{TYPE_NAMES[aux['type']]}:{aux['value']!r}"]
    code, _, err = run(capsys, *argv)
    invalid = cfg["primary"] >= 12 or (cfg["params"].get("USE_MOTOR_PARAM") and cfg["battery"] == 0)
    assert code == (1 if invalid else 0), err
    with outputs.open() as f:
        rows = list(csv.reader(f))
    assert rows[0] == [f"raw_{i}" for i in range(14)] + [f"pwm_us_{i}" for i in range(14)]
    assert len(rows) == len(cfg["cases"]) + 1
    for case, row in zip(cfg["cases"], rows[1:], strict=True):
        raw = np.array([float(x) for x in row[:14]])
        pwm = np.array([int(x) for x in row[14:]])
        assert np.abs(raw - np.array(case["raw"])).max() <= 1e-5
        assert np.abs(pwm - np.array(case["pwm_us"])).max() <= 1


def test_mix_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "mix", "--mixer", "quad_x", "--u", "0,0,-1,0.5,0,0", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data) == {"outputs", "warnings", "errors"}
    assert [o["channel"] for o in data["outputs"]] == list(range(14))
    assert {tuple(sorted(o)) for o in data["outputs"]} == {("channel", "pwm_us", "raw", "type")}
    assert [o["type"] for o in data["outputs"][:5]] == ["motor"] * 4 + ["aux"]


def test_user_guide_saturation_example(capsys: pytest.CaptureFixture[str]) -> None:
    # Full throttle plus the roll command that alone moves the motors by +-0.5: two motors at
    # 2000 us and two at 1333 us (the user guide's saturation example).
    from flightmix import canned_mixer

    qx = 0.5 / abs(float(canned_mixer("quad_x").matrix[3, 0]))
    code, out, _ = run(capsys, "mix", "--mixer", "quad_x", "--u", f"0,0,-1,{qx!r},0,0", "--json")
    assert code == 0
    pwm = sorted(o["pwm_us"] for o in json.loads(out)["outputs"][:4])
    assert pwm == [1333, 1333, 2000, 2000]


def test_show_json_contract(capsys: pytest.CaptureFixture[str]) -> None:
    reference = json.loads((DATA / "firmware_canned_mixers.json").read_text())
    for mixer_id in range(11):
        code, out, _ = run(capsys, "show", str(mixer_id), "--json")
        assert code == 0
        data = json.loads(out)
        assert set(data) == {"name", "id", "output_types", "pwm_rate_hz", "matrix", "effectiveness"}
        assert data["id"] == mixer_id
        assert len(data["output_types"]) == 10 and len(data["pwm_rate_hz"]) == 10
        assert np.abs(np.array(data["matrix"]) - reference[str(mixer_id)]["primary"]).max() < 2e-6
        assert (data["effectiveness"] is None) == (mixer_id in (9, 10))


def test_show_text_labels_rows_and_columns(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "show", "hex_x")
    assert code == 0
    lines = out.splitlines()
    assert "out0" in lines[1] and "out9" in lines[1]
    for label in ("Fx", "Fy", "Fz", "Qx", "Qy", "Qz", "u6", "u9", "type", "Hz"):
        assert any(line.startswith(label) for line in lines), label


def test_show_a_parameter_file(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "show", str(DATA / "example-saved-params-vtail.yaml"), "--json")
    assert code == 0
    assert json.loads(out)["id"] == 10


def test_params_writes_what_the_board_holds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    reference = json.loads((DATA / "firmware_canned_mixers.json").read_text())
    out = tmp_path / "board.yaml"
    code, _, err = run(capsys, "params", "--mixer", "quad_x", "--secondary", "vtail",
                       "--set", "FAILSAFE_THR=0.3", "-o", str(out))  # fmt: skip
    assert code == 0, err
    p = load_params(out)
    # The firmware would pseudo-invert a canned vtail secondary (the table changes): its table
    # is written as a custom secondary instead, so offboard commands get the vtail mixer.
    assert p["PRIMARY_MIXER"] == 2 and p["SECONDARY_MIXER"] == 11
    assert "would be pseudo-inverted" in err
    assert p["FAILSAFE_THR"] == pytest.approx(0.3)
    pri = np.array([[p[f"PRI_MIXER_{a}_{b}"] for b in range(10)] for a in range(10)])
    sec = np.array([[p[f"SEC_MIXER_{a}_{b}"] for b in range(10)] for a in range(10)])
    assert np.abs(pri - reference["2"]["primary"]).max() < 2e-6
    assert np.abs(sec - reference["10"]["primary"]).max() < 2e-6
    assert np.abs(sec - reference["10"]["secondary"]).max() > 0.1
    code, _, err = run(capsys, "params", "--mixer", "quad_x", "--secondary", "quad_plus",
                       "-o", str(tmp_path / "plus.yaml"))  # fmt: skip
    assert code == 0 and load_params(tmp_path / "plus.yaml")["SECONDARY_MIXER"] == 1
    assert [p[f"PRI_MIXER_OUT_{i}"] for i in range(10)] == [2, 2, 2, 2, 0, 0, 0, 0, 0, 0]
    # never overwrite without --force
    before = out.read_bytes()
    code, _, err = run(capsys, "params", "--mixer", "quad_plus", "-o", str(out))
    assert code == 2 and "--force" in err and out.read_bytes() == before
    code, _, _ = run(capsys, "params", "--mixer", "quad_plus", "-o", str(out), "--force")
    assert code == 0 and load_params(out)["PRIMARY_MIXER"] == 1


def test_mix_set_and_mixer_with_params(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    board = DATA / "example-saved-params-vtail.yaml"
    # --mixer with --params sets PRIMARY_MIXER; --set applies last
    code, out, _ = run(capsys, "mix", "--params", str(board), "--mixer", "quad_x",
                       "--set", "FIXED_WING=0", "--set", "ARM_SPIN_MOTORS=0",
                       "--u", "0,0,-0.05,0,0,0", "--json")  # fmt: skip
    assert code == 0
    outputs = json.loads(out)["outputs"]
    assert [o["type"] for o in outputs[:4]] == ["motor"] * 4
    assert [o["pwm_us"] for o in outputs[:4]] == [1050] * 4


def test_invalid_primary_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(
        capsys, "mix", "--set", "PRIMARY_MIXER=255", "--u", "0,0,-0.5,0,0,0", "--json"
    )
    assert code == 1
    assert all(o["pwm_us"] == 1000 for o in json.loads(out)["outputs"])
    assert "Invalid mixer" in err


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["mix", "--mixer", "quad_y"], "unknown mixer"),
        (["mix", "--mixer", "quad_x", "--u", "0,0,nan,0,0,0"], "Fz"),
        (["mix", "--mixer", "quad_x", "--u", "0,0,inf,0,0,0"], "finite"),
        (["mix", "--mixer", "quad_x", "--u", "1,2,3"], "6 or 10"),
        (["mix", "--mixer", "quad_x", "--u", "0,0,x,0,0,0"], "Fz"),
        (["mix", "--mixer", "quad_x", "--set", "MIXER=2"], "MIXER"),
        (["mix", "--mixer", "quad_x", "--set", "PRI_MIXER_OUT_3=4.2"], "PRI_MIXER_OUT_3"),
        (["mix", "--mixer", "quad_x", "--set", "NOEQUALS"], "NAME=VALUE"),
        (
            ["mix", "--mixer", "quad_x", "--u", "0,0,0.5,0,0,0", "--override", "sideways"],
            "override",
        ),
        (["mix", "--mixer", "quad_x", "--u", "0,0,0.5,0,0,0", "--aux", "4:laser:1"], "aux"),
        (["mix", "--mixer", "quad_x", "--u", "0,0,0.5,0,0,0", "--aux", "14:servo:1"], "0..13"),
        (["mix", "--mixer", "quad_x", "--battery", "nan"], "battery"),
        (["mix", "--params", "/nonexistent/params.yaml"], "params.yaml"),
        (["mix", "--mixer", "quad_x", "--input", "x.csv"], "--output"),
        (["show", "octo_y"], "unknown mixer"),
        (["frobnicate"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_one_line(
    argv: list[str], needle: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) if argv == ["frobnicate"] else _no_raise() as ctx:
        code = main(argv)
    if ctx is not None and hasattr(ctx, "value"):
        code = ctx.value.code
    _, err = capsys.readouterr()
    assert code == 2
    assert needle in err
    assert len(err.strip().splitlines()) == 1
    assert "Traceback" not in err


class _no_raise:
    def __enter__(self) -> None:
        return None

    def __exit__(self, *exc: object) -> bool:
        return False


def test_batch_bad_rows_name_file_line_and_column(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    commands = tmp_path / "commands.csv"
    commands.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-0.5,0,0,0\n0,0,nan,0,0,0\n")
    out = tmp_path / "out.csv"
    code, _, err = run(
        capsys, "mix", "--mixer", "quad_x", "--input", str(commands), "--output", str(out)
    )
    assert code == 2
    assert f"{commands}:3: Fz" in err
    assert not out.exists()


def test_batch_refuses_to_overwrite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    commands = tmp_path / "commands.csv"
    commands.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-0.5,0,0,0\n")
    out = tmp_path / "out.csv"
    out.write_text("precious\n")
    code, _, err = run(
        capsys, "mix", "--mixer", "quad_x", "--input", str(commands), "--output", str(out)
    )
    assert code == 2 and "--force" in err and out.read_text() == "precious\n"
    code, _, _ = run(
        capsys,
        "mix",
        "--mixer",
        "quad_x",
        "--input",
        str(commands),
        "--output",
        str(out),
        "--force",
    )
    assert code == 0 and out.read_text().startswith("raw_0,")


def test_python_m_flightmix_runs_and_fails_cleanly(tmp_path: Path) -> None:
    ok = subprocess.run([sys.executable, "-m", "flightmix", "show", "quad_x"],
                        capture_output=True, text=True, check=False)  # fmt: skip
    assert ok.returncode == 0 and "quad_x" in ok.stdout
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "- {name: PRIMARY_MIXER, type: 6, value: 2}\n"
        "- {name: PRI_MIXER_OUT_3, type: 6, value: 4.2}\n"
    )
    res = subprocess.run([sys.executable, "-m", "flightmix", "mix", "--params", str(bad)],
                         capture_output=True, text=True, check=False)  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert f"{bad}:2: PRI_MIXER_OUT_3" in res.stderr


def test_readme_first_command_example_exists() -> None:
    readme = (ROOT / "README.md").read_text()
    assert "examples/params/quad_x.yaml" in readme
    assert load_params(ROOT / "examples" / "params" / "quad_x.yaml")["PRIMARY_MIXER"] == 2


def test_custom_file_as_secondary_keeps_its_matrix(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    custom = tmp_path / "custom.yaml"
    custom.write_text(
        "- name: PRIMARY_MIXER\n  type: 6\n  value: 11\n"
        "- name: PRI_MIXER_OUT_0\n  type: 6\n  value: 2\n"
        "- name: PRI_MIXER_PWM_0\n  type: 9\n  value: 490\n"
        "- name: PRI_MIXER_2_0\n  type: 9\n  value: -1\n"
        "- name: PRI_MIXER_3_0\n  type: 9\n  value: 0.5\n"
    )
    out = tmp_path / "board.yaml"
    code, _, err = run(
        capsys, "params", "--mixer", "quad_x", "--secondary", str(custom), "-o", str(out)
    )
    assert code == 0, err
    p = load_params(out)
    assert p["SECONDARY_MIXER"] == 11
    assert p["SEC_MIXER_2_0"] == -1.0 and p["SEC_MIXER_3_0"] == 0.5
    from flightmix import canned_mixer  # quad X primary, the firmware's float32 inverse

    assert p["PRI_MIXER_2_0"] == float(canned_mixer("quad_x").matrix[2, 0])
    assert p["PRI_MIXER_OUT_0"] == 2


def test_params_sets_the_mode_of_the_mixer(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for mixer, fixed_wing, axis in (("quad_x", 0, 2), ("fixedwing", 1, 0), ("vtail", 1, 0)):
        out = tmp_path / f"{mixer}.yaml"
        assert run(capsys, "params", "--mixer", mixer, "-o", str(out))[0] == 0
        p = load_params(out)
        assert (p["FIXED_WING"], p["RC_F_AXIS"]) == (fixed_wing, axis)


def test_params_reports_what_the_firmware_would_say(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "p.yaml"
    code, _, err = run(
        capsys, "params", "--mixer", "quad_x", "--set", "USE_MOTOR_PARAM=1", "-o", str(out)
    )  # flightmix check's error: refused, nothing written
    assert code == 2 and "would reject it: motor-param-canned: USE_MOTOR_PARAM = 1" in err
    assert len(err.splitlines()) == 1 and not out.exists()
    code, _, err = run(capsys, "params", "--mixer", "quad_x", "--set", "PRIMARY_MIXER=255",
                       "-o", str(tmp_path / "q.yaml"))  # fmt: skip
    assert code == 2 and "primary-invalid" in err and not (tmp_path / "q.yaml").exists()


def test_set_errors_do_not_blame_the_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    board = tmp_path / "board.yaml"
    assert run(capsys, "params", "--mixer", "quad_x", "-o", str(board))[0] == 0
    code, _, err = run(capsys, "mix", "--params", str(board), "--mixer", "custom",
                       "--set", "PRI_MIXER_OUT_1=9")  # fmt: skip
    assert code == 2
    assert "PRI_MIXER_OUT_1: expected an integer 0..3" in err and str(board) not in err


@pytest.mark.parametrize(
    "argv",
    [
        ["mix", "--mixer", "quad_x", "--set", "MOTOR_IDLE_THR=1" + "0" * 400],
        ["mix", "--mixer", "quad_x", "--set", "PRIMARY_MIXER=1_1"],
        ["mix", "--mixer", "quad_x", "--rho", "1e39"],
        ["mix", "--mixer", "quad_x", "--rho", "0"],
        ["mix", "--mixer", "quad_x", "--battery", "1e39"],
        ["mix", "--mixer", "quad_x", "--aux", "4:servo:1e39"],
        ["mix", "--mixer", "quad_x", "--u", "0,0,1e39,0,0,0"],
    ],
)
def test_out_of_range_values_are_bad_input(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = run(capsys, *argv)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err


def test_overflowing_sum_gives_null_json_and_idle_pulse(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "mix", "--mixer", "quad_x", "--u", "0,0,-3e38,-3e38,0,0", "--json")
    data = json.loads(out)  # valid JSON, no NaN literal
    assert code == 0
    assert all(o["pwm_us"] in range(1000, 2001) for o in data["outputs"])


def test_motor_model_without_battery_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "mix", "--set", "PRIMARY_MIXER=11", "--set", "USE_MOTOR_PARAM=1",
                       "--set", "PRI_MIXER_OUT_0=2", "--u", "0,0,-1,0,0,0")  # fmt: skip
    assert code == 0
    assert "BATT_VOLT_MAX" in err
