"""The board extra (issue 21, item 6; issue 23, item 4): the MAVLink code is generated from our
dialect and shipped, so the board link over UDP needs no pymavlink; a serial port (pymavlink's
mavutil) without it gives the one-line install hint (exit 2); an unknown name in a pushed file is
the board having no such parameter (exit 1).

The first tests hide pymavlink (they also run where it is not installed).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from flightmix import cli

sys.path.insert(0, str(Path(__file__).parent))
from board_emulator import BoardEmulator

ROOT = Path(__file__).resolve().parents[2]
QUAD_X = ROOT / "examples" / "params" / "quad_x.yaml"
HINT = "flightmix: error: serial ports need pymavlink: pip install 'flightmix[board]'\n"


@pytest.fixture
def no_pymavlink(monkeypatch: pytest.MonkeyPatch) -> None:
    """Make ``import pymavlink`` fail, with the board modules not yet imported."""
    monkeypatch.setitem(sys.modules, "pymavlink", None)
    for name in list(sys.modules):
        if name.startswith("pymavlink.") or name.startswith("flightmix.board."):
            monkeypatch.delitem(sys.modules, name)


@pytest.mark.parametrize(
    "args, code",
    [
        (["pull", "-o", "{tmp}/saved.yaml"], 0),
        (["push", str(QUAD_X)], 0),
        (["push", str(QUAD_X), "--write"], 0),
        (["push", str(QUAD_X), "--dry-run", "--json"], 0),
        (["diff", str(QUAD_X)], 1),
        (["diff", str(QUAD_X), "--json"], 1),
    ],
    ids=["pull", "push", "push-write", "push-dry-run", "diff", "diff-json"],
)
def test_every_subcommand_over_udp_works_without_pymavlink(
    no_pymavlink: None, args: list[str], code: int, tmp_path: Path
) -> None:
    with BoardEmulator() as emu:
        port = f"127.0.0.1:{emu.address[1]}"
        argv = ["board", *(a.format(tmp=tmp_path) for a in args), "--udp", port]
        assert cli.main(argv) == code
    assert "pymavlink" not in sys.modules or sys.modules["pymavlink"] is None


@pytest.mark.parametrize(
    "args",
    [["pull", "-o", "{tmp}/saved.yaml"], ["push", str(QUAD_X), "--write"], ["diff", str(QUAD_X)]],
    ids=["pull", "push-write", "diff"],
)
def test_a_serial_port_without_pymavlink_gives_the_install_hint(
    no_pymavlink: None, args: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["board", *(a.format(tmp=tmp_path) for a in args), "--device", "/dev/ttyACM0"]
    assert cli.main(argv) == 2
    out, err = capsys.readouterr()
    assert err == HINT and out == ""
    assert not (tmp_path / "saved.yaml").exists()


def test_without_pymavlink_the_command_prints_no_traceback(tmp_path: Path) -> None:
    """The installed command in a fresh interpreter where pymavlink cannot be imported."""
    blocker = tmp_path / "sitecustomize.py"
    blocker.write_text(
        "import sys\n"
        "class _Block:\n"
        "    def find_spec(self, name, path=None, target=None):\n"
        "        if name == 'pymavlink' or name.startswith('pymavlink.'):\n"
        "            raise ModuleNotFoundError(f'No module named {name!r}', name=name)\n"
        "        return None\n"
        "sys.meta_path.insert(0, _Block())\n"
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), str(ROOT / "src")])}
    port = ["--udp", "127.0.0.1:9", "--timeout", "0.2"]
    for sub in (["push", str(QUAD_X)], ["diff", str(QUAD_X)]):
        run = subprocess.run(
            [sys.executable, "-m", "flightmix", "board", *sub, *port],
            capture_output=True,
            text=True,
            env=env,
            timeout=60,
        )
        assert run.returncode == 2, run.stderr
        assert run.stderr == (
            "flightmix: error: udp:127.0.0.1:9: no board answered (waited 0.2 s)\n"
        )
    run = subprocess.run(
        [sys.executable, "-m", "flightmix", "board", "diff", str(QUAD_X), "--device", "/dev/tty0"],
        capture_output=True,
        text=True,
        env=env,
        timeout=60,
    )
    assert (run.returncode, run.stderr, run.stdout) == (2, HINT, "")


def test_unknown_name_is_a_parameter_the_board_does_not_have(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "unknown.yaml"
    path.write_text(
        "- {name: NO_SUCH_PARAM, type: 9, value: 1.0}\n"
        "- {name: PROP_CT, type: 9, value: 0.08}\n"
        "- {name: NUM_MOTORS, type: 6, value: 4.5}\n"
    )
    with BoardEmulator() as emu:
        port = f"127.0.0.1:{emu.address[1]}"
        # flightmix check finds the unknown name an error: refused without --force ...
        assert cli.main(["board", "push", str(path), "--udp", port]) == 2
        assert "NO_SUCH_PARAM" in capsys.readouterr().err
        # ... and with --force it is named as the board not having it.
        assert cli.main(["board", "push", str(path), "--udp", port, "--force", "--write"]) == 1
        out, err = capsys.readouterr()
        assert emu.get("PROP_CT") == pytest.approx(0.08)  # the rest was pushed and verified
        assert emu.stored_value("PROP_CT") != pytest.approx(0.08)  # but not stored
        assert not any(event == "set" and name == "NO_SUCH_PARAM" for event, name in emu.log)
    lines = err.splitlines()
    unknown = [line for line in lines if "NO_SUCH_PARAM" in line]
    assert unknown == [
        "flightmix: NO_SUCH_PARAM: the board has no parameter named NO_SUCH_PARAM (not among "
        "the 333 it lists; a board is silent about unknown names): not set, not confirmed"
    ]
    # A name the board has, with a value it would not take, is still said so.
    assert any(
        line.startswith("flightmix: NUM_MOTORS: not a value the board would take") for line in lines
    )
    assert "not a value the board would take" not in unknown[0]
    assert "NOT stored to flash" in out
