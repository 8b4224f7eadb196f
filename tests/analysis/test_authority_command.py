"""``flightmix authority``: the JSON contract, failures, thrust options, plot and errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flightmix.cli import main

ROOT = Path(__file__).resolve().parents[2]


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_json_contract_quad_and_hex(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "authority", "quad_x", "--json", "--thrust-fraction", "0.5")
    assert code == 0
    data = json.loads(out)
    assert set(data) >= {"target", "failed", "rank", "thrust_fraction", "hover", "attainable",
                         "strategies", "warnings"}  # fmt: skip
    assert data["rank"] == 4 and data["failed"] == []
    assert data["hover"]["feasible"] and data["hover"]["controllable"]
    assert data["attainable"]["axis_limits"]["Qz"] == pytest.approx([-1.6, 1.6])
    # a quad's matrix is square: every pseudo-inverse mixer delivers all of it
    assert data["strategies"]["firmware"]["fraction"] == pytest.approx(1.0)
    assert data["strategies"]["optimal"]["fraction"] == pytest.approx(1.0)
    code, out, _ = run(capsys, "authority", "hex_x", "--json", "--thrust-fraction", "0.3")
    hexa = json.loads(out)["strategies"]
    assert 0.2 < hexa["firmware"]["fraction"] < 0.3  # about a quarter
    assert hexa["optimal"]["fraction"] == pytest.approx(1.0)
    assert all(0.0 <= v["fraction"] <= 1.0 for v in hexa.values())


def test_failed_motor_on_a_hex_is_not_controllable(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "authority", "hex_x", "--failed", "0", "--thrust-fraction",
                       "0.3", "--json", "--strategy", "optimal")  # fmt: skip
    data = json.loads(out)
    assert code == 1
    assert data["rank"] == 4 and data["failed"] == [0]  # a rank check says "fine"
    # With the idle floor (0.1) the opposite rotor cannot stop, so zero torque is out of reach
    # altogether (with a floor of 0 hover sits on the boundary: ACAI 0, see the Du tests).
    assert not data["hover"]["feasible"] and not data["hover"]["controllable"]
    assert data["hover"]["acai"] < 0.0
    assert list(data["strategies"]) == ["optimal"]


def test_text_report_and_airframe_thrust(capsys: pytest.CaptureFixture[str]) -> None:
    airframe = str(ROOT / "examples" / "airframes" / "quad_x.yaml")
    code, out, _ = run(capsys, "authority", airframe, "--strategy", "firmware")
    assert code == 0
    assert "authority at thrust" in out and " N" in out and "firmware" in out
    assert "hover: can hover" in out


def test_plot_written_and_not_overwritten(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    png = tmp_path / "a.png"
    code, _, err = run(capsys, "authority", "hex_x", "--plot", str(png), "--strategy", "firmware")
    assert code == 0 and png.read_bytes()[:4] == b"\x89PNG"
    code, _, err = run(capsys, "authority", "hex_x", "--plot", str(png))
    assert code == 2 and "exists" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["quad_x", "--failed", "7"], "not a motor output"),
        (["quad_x", "--failed", "x"], "expected output numbers"),
        (["quad_x", "--thrust-n", "5"], "normalised mixer"),
        (["quad_x", "--thrust-fraction", "2"], "fraction 0..1"),
        (["fixedwing"], "multirotors"),
        (["no_such_mixer"], "no_such_mixer"),
    ],
)
def test_bad_input_one_line_exit_2(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(main(["authority", *argv]))
    _, err = capsys.readouterr()
    assert exc.value.code == 2
    assert message in err and len(err.strip().splitlines()) == 1


def test_design_failed_and_give_up(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from flightmix.params import load_params

    airframe = str(ROOT / "examples" / "airframes" / "hex_x.yaml")
    out = tmp_path / "degraded.yaml"
    code, _, err = run(capsys, "design", airframe, "--failed", "0", "-o", str(out))
    assert code == 1 and "--give-up Qz would work" in err and not out.exists()
    code, text, err = run(capsys, "design", airframe, "--failed", "0", "--give-up", "Qz",
                          "-o", str(out))  # fmt: skip
    assert code == 0 and "REDUCED-ATTITUDE MIXER" in err and "degraded design" in text
    p = load_params(out)
    assert all(p.float_value(f"PRI_MIXER_{a}_0") == 0.0 for a in range(2, 6))
    assert all(p.float_value(f"PRI_MIXER_5_{b}") == 0.0 for b in range(6))
    code, _, _ = run(capsys, "check", str(out))
    assert code == 1  # undeclared, the missing yaw authority is an error
