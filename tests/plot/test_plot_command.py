"""``flightmix plot``: files written atomically, refusals, errors, and life without matplotlib."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from flightmix.atomic import write_bytes_atomic
from flightmix.cli import main
from flightmix.errors import OutputExistsError
from flightmix.params import save_params
from flightmix.params._paramset import ParamSet

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
PNG = b"\x89PNG\r\n\x1a\n"


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_write_bytes_atomic(tmp_path: Path) -> None:
    target = tmp_path / "a.bin"
    write_bytes_atomic(target, b"\x00\x01")
    assert target.read_bytes() == b"\x00\x01"
    with pytest.raises(OutputExistsError, match="pass force=True"):
        write_bytes_atomic(target, b"new")
    assert target.read_bytes() == b"\x00\x01"
    write_bytes_atomic(target, b"new", force=True)
    assert target.read_bytes() == b"new"
    assert sorted(os.listdir(tmp_path)) == ["a.bin"]  # no temporary file left


def test_plot_subcommand_is_registered(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["plot", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "--authority" in out and "MIXER|PARAMS|AIRFRAME" in out


class TestWithMatplotlib:
    @pytest.fixture(autouse=True)
    def _needs_matplotlib(self) -> None:
        pytest.importorskip("matplotlib")

    def test_png_then_refuse_then_force(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        out = tmp_path / "quad.png"
        code, _, err = run(capsys, "plot", "quad_x", "-o", str(out))
        assert code == 0 and out.read_bytes().startswith(PNG)
        assert "quad_x: 4 rotors" in err
        before = out.read_bytes()
        code, _, err = run(capsys, "plot", "hex_x", "-o", str(out))
        assert code == 2 and "exists; use --force" in err and len(err.splitlines()) == 1
        assert out.read_bytes() == before
        code, _, _ = run(capsys, "plot", "hex_x", "-o", str(out), "--force", "--authority")
        assert code == 0 and out.read_bytes() != before
        assert sorted(os.listdir(tmp_path)) == ["quad.png"]

    @pytest.mark.parametrize(("suffix", "magic"), [(".svg", b"<?xml"), (".pdf", b"%PDF")])
    def test_vector_formats(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str], suffix: str, magic: bytes
    ) -> None:
        out = tmp_path / f"y6{suffix}"
        assert run(capsys, "plot", "7", "-o", str(out))[0] == 0
        assert out.read_bytes().startswith(magic)

    @pytest.mark.parametrize(
        "source", ["params/quad_x.yaml", "params/vtail-board.yaml", "airframes/quadplane.yaml"]
    )
    def test_example_files(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str], source: str
    ) -> None:
        path = EXAMPLES / source
        if not path.exists():
            pytest.skip(f"{source} is not in examples/")
        out = tmp_path / "file.png"
        code, _, err = run(capsys, "plot", str(path), "-o", str(out), "--authority")
        assert code == 0, err
        assert out.read_bytes().startswith(PNG)

    def test_custom_mixer_file(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        values: dict[str, object] = {"PRIMARY_MIXER": 11}
        for b, (qx, qy, qz) in enumerate([(-1, 1, 1), (-1, -1, -1), (1, -1, 1), (1, 1, -1)]):
            values |= {f"PRI_MIXER_OUT_{b}": 2, f"PRI_MIXER_PWM_{b}": 490}
            values |= {f"PRI_MIXER_2_{b}": -1.0, f"PRI_MIXER_3_{b}": 0.5 * qx}
            values |= {f"PRI_MIXER_4_{b}": 0.5 * qy, f"PRI_MIXER_5_{b}": 0.25 * qz}
        params = tmp_path / "custom.yaml"
        save_params(ParamSet.from_mapping(values), params)
        code, _, err = run(capsys, "plot", str(params), "-o", str(tmp_path / "c.png"))
        assert code == 0, err

    def test_airframe_file(self, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
        af = tmp_path / "tri.yaml"
        af.write_text(
            "name: tri\nmass_kg: 1.2\nbattery_max_v: 12.6\n"
            "propeller: {diameter_m: 0.2, ct: 0.1, cq: 0.006}\n"
            "motor: {resistance_ohm: 0.1, kv_rpm_per_v: 900, no_load_current_a: 0.5}\nrotors:\n"
            "  - {output: 0, arm_m: 0.25, angle_deg: 60, spin: CCW}\n"
            "  - {output: 1, arm_m: 0.25, angle_deg: 180, spin: CW}\n"
            "  - {output: 2, arm_m: 0.25, angle_deg: 300, spin: CCW}\n",
            encoding="utf-8",
        )
        # uncontrollable in yaw: the top view is still drawn, --authority says why not
        code, _, err = run(capsys, "plot", str(af), "-o", str(tmp_path / "tri.png"))
        assert code == 0, err
        code, _, err = run(capsys, "plot", str(af), "-o", str(tmp_path / "a.png"), "--authority")
        assert code == 2 and "no authority: no mixer can be designed" in err

    @pytest.mark.parametrize(
        ("argv", "message"),
        [
            (["nope", "-o", "x.png"], "unknown mixer 'nope'"),
            (["quad_x", "-o", "x.gif"], "expected a .png, .svg or .pdf"),
            (["missing.yaml", "-o", "x.png"], "missing.yaml: no such file"),
            (["quad_x", "-o", "x.png", "--dpi", "0"], "--dpi"),
        ],
    )
    def test_bad_input_is_one_line_exit_2(
        self,
        tmp_path: Path,
        capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch,
        argv: list[str],
        message: str,
    ) -> None:
        monkeypatch.chdir(tmp_path)
        code, _, err = run(capsys, "plot", *argv)
        assert code == 2 and message in err and len(err.strip().splitlines()) == 1
        assert os.listdir(tmp_path) == []

    def test_invalid_primary_mixer(
        self, tmp_path: Path, capsys: pytest.CaptureFixture[str]
    ) -> None:
        params = tmp_path / "board.yaml"
        save_params(ParamSet.from_mapping({"PRIMARY_MIXER": 255}), params)
        code, _, err = run(capsys, "plot", str(params), "-o", str(tmp_path / "b.png"))
        assert code == 2 and "not a valid mixer" in err


def test_without_matplotlib(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib -> ImportError
    code, _, err = run(capsys, "plot", "quad_x", "-o", str(tmp_path / "q.png"))
    assert code == 2
    assert err.strip().splitlines() == [
        "flightmix: error: pictures need matplotlib: install flightmix[plot] "
        "(pip install 'flightmix[plot]')"
    ]
    assert os.listdir(tmp_path) == []


def test_cli_imports_without_matplotlib() -> None:
    code = (
        "import sys; sys.modules['matplotlib'] = None\n"
        "import flightmix.cli._plot, flightmix.plot._source, flightmix.plot._draw\n"
        "from flightmix.cli import main\n"
        "raise SystemExit(main(['plot', 'quad_x', '-o', 'never.png']))\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    }
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=False
    )
    assert result.returncode == 2, result.stderr
    assert "install flightmix[plot]" in result.stderr
    assert "Traceback" not in result.stderr
    assert not (ROOT / "never.png").exists()


def test_canned_mixer_with_motor_parameters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    params = tmp_path / "board.yaml"
    save_params(ParamSet.from_mapping({"PRIMARY_MIXER": 2, "USE_MOTOR_PARAM": 1}), params)
    assert run(capsys, "plot", str(params), "-o", str(tmp_path / "top.png"))[0] == 0
    code, _, err = run(capsys, "plot", str(params), "-o", str(tmp_path / "a.png"), "--authority")
    assert code == 2 and "USE_MOTOR_PARAM = 1 with the canned mixer quad_x" in err


BAD_FILES = {
    "invalid.yaml": "- {name: PRIMARY_MIXER, type: 6, value: 255}\n",
    "nomotor.yaml": "- {name: PRIMARY_MIXER, type: 6, value: 11}\n",
    "zeromotor.yaml": (
        "- {name: PRIMARY_MIXER, type: 6, value: 11}\n"
        "- {name: PRI_MIXER_OUT_0, type: 6, value: 2}\n"
    ),
    "broken.yaml": "- {name: PRIMARY_MIXER, type: 6, value: [1, 2\n",
    "badvalue.yaml": "- {name: PRIMARY_MIXER, type: 6, value: abc}\n",
    "badairframe.yaml": "name: x\nrotors: 5\n",
    "empty.yaml": "",
}


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["nope", "-o", "x.png"], "unknown mixer 'nope'"),
        (["12", "-o", "x.png"], "unknown canned mixer id 12"),
        (["invalid.yaml", "-o", "x.png"], "PRIMARY_MIXER = 255 is not a valid mixer"),
        (["invalid.yaml", "-o", "x.png", "--authority"], "PRIMARY_MIXER = 255"),
        (["nomotor.yaml", "-o", "x.png"], "nomotor.yaml: the mixer drives no motor or servo"),
        (["zeromotor.yaml", "-o", "x.png"], "zero for every motor and servo (out0)"),
        (["broken.yaml", "-o", "x.png"], "broken.yaml:2: malformed YAML"),
        (["badvalue.yaml", "-o", "x.png"], "PRIMARY_MIXER: expected an integer"),
        (["badairframe.yaml", "-o", "x.png"], "badairframe.yaml"),
        (["empty.yaml", "-o", "x.png"], "empty.yaml"),
        (["sub", "-o", "x.png"], "sub: is a directory"),
        (["quad_x", "-o", "x.bmp"], "expected a .png, .svg or .pdf"),
        (["quad_x", "-o", "x"], "expected a .png, .svg or .pdf"),
        (["quad_x", "-o", "sub"], "sub: is a directory"),
        (["quad_x", "-o", "dir.png", "--force"], "dir.png: is a directory"),
        (["quad_x", "-o", "nowhere/x.png"], "directory nowhere does not exist"),
        (["quad_x", "-o", "x.png", "--dpi", "inf"], "--dpi: expected a number from 10 to 600"),
        (["quad_x", "-o", "x.png", "--dpi", "nan"], "--dpi"),
        (["quad_x", "-o", "taken.png"], "taken.png: exists; use --force"),
    ],
)
def test_bad_sources_and_outputs_one_line_exit_2(
    tmp_path: Path, argv: list[str], message: str
) -> None:
    """Through a real process: one line on stderr, exit 2, no traceback, nothing written."""
    for name, text in BAD_FILES.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    (tmp_path / "sub").mkdir()
    (tmp_path / "dir.png").mkdir()
    (tmp_path / "taken.png").write_bytes(b"keep")
    before = sorted(os.listdir(tmp_path))
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    }
    result = subprocess.run(
        [sys.executable, "-m", "flightmix", "plot", *argv],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        check=False,
        timeout=300,
    )
    err = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(err) == 1 and message in err[0], result.stderr
    assert err[0].startswith("flightmix: error: ")
    assert result.stdout == ""
    assert sorted(os.listdir(tmp_path)) == before
    assert (tmp_path / "taken.png").read_bytes() == b"keep"


def test_importing_the_cli_does_not_import_matplotlib() -> None:
    code = (
        "import flightmix.cli, sys; import flightmix.cli._plot\n"
        "import flightmix.plot._source, flightmix.plot._draw, flightmix.plot._gallery\n"
        "try:\n"
        "    flightmix.cli.main(['plot', '--help'])  # builds the parser, prints the help\n"
        "except SystemExit:\n"
        "    pass\n"
        "print('matplotlib' in sys.modules)\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    }
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=False
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip().splitlines()[-1] == "False"
