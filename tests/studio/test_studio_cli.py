"""``flightmix studio`` as a user runs it: a real process that prints its address, answers, and
ends cleanly on SIGTERM and Ctrl-C; bad input is one line and exit 2."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

from flightmix.cli import main

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "FLIGHTMIX_COMPILE_NOTES": "0"}


def start(folder: Path, *extra: str) -> tuple[subprocess.Popen[str], str]:
    """The studio on a free port, and the URL it printed."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "flightmix", "studio", str(folder), "--port", "0",
         "--no-browser", *extra],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV,
    )  # fmt: skip
    assert proc.stdout is not None
    line = proc.stdout.readline()
    assert line.startswith("flightmix studio: http://"), (line, proc.stderr and proc.stderr.read())
    return proc, line.removeprefix("flightmix studio: ").strip()


def stop(proc: subprocess.Popen[str], sig: int) -> tuple[int, str]:
    """Send ``sig``; the exit code and stderr (within 15 s)."""
    t0 = time.monotonic()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=15)
    assert time.monotonic() - t0 < 10, "the studio took too long to stop"
    return proc.returncode, err


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_the_studio_serves_then_stops_cleanly(tmp_path: Path, sig: int) -> None:
    proc, url = start(tmp_path)
    try:
        assert url.startswith("http://127.0.0.1:") and url.endswith("/")
        with urllib.request.urlopen(url + "api/examples", timeout=10) as answer:
            data = json.loads(answer.read())
        assert "hex_x" in [a["name"] for a in data["airframes"]]
        with urllib.request.urlopen(url, timeout=10) as answer:
            assert b'name="flightmix-token"' in answer.read()
    finally:
        code, err = stop(proc, sig)
    assert code == 0, err
    assert "Traceback" not in err and err.strip() == ""
    assert list(tmp_path.iterdir()) == []  # nothing left behind


def test_a_missing_dir_is_one_line_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["studio", str(tmp_path / "none"), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no such folder" in err
    (tmp_path / "file").write_text("x", encoding="utf-8")
    assert main(["studio", str(tmp_path / "file"), "--no-browser"]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_a_port_in_use_is_one_line_exit_2(tmp_path: Path) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen(1)
        port = str(taken.getsockname()[1])
        done = subprocess.run(
            [sys.executable, "-m", "flightmix", "studio", str(tmp_path), "--port", port,
             "--no-browser"],
            capture_output=True, text=True, env=ENV, timeout=60,
        )  # fmt: skip
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr.count("\n") == 1 and done.stderr.startswith("flightmix: error: cannot serve")
    assert "Address already in use" in done.stderr and "another --port" in done.stderr


@pytest.mark.parametrize(
    "args", [["--port", "70000"], ["--port", "x"], ["--udp", "a", "--device", "b"]]
)
def test_bad_arguments_are_usage_errors(
    args: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["studio", *args])
    assert caught.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--udp", "garbage"], "--udp 'garbage': expected HOST:PORT"),
        (["--device", "/nonexistent/tty"], "--device /nonexistent/tty: no such serial port"),
        (["--host", "192.0.2.1"], "cannot serve on 192.0.2.1:0: "),  # not this machine
    ],
)
def test_a_bad_board_or_host_is_one_line_before_serving(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], args: list[str], words: str
) -> None:
    assert main(["studio", str(tmp_path), "--port", "0", "--no-browser", *args]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1 and words in captured.err


def test_a_host_beyond_this_machine_is_warned_about(tmp_path: Path) -> None:
    proc, _ = start(tmp_path, "--host", "0.0.0.0")
    code, err = stop(proc, signal.SIGTERM)
    assert code == 0
    assert "warning: --host 0.0.0.0: the studio is reachable from the network" in err


def test_without_the_studio_extra_one_line_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import flightmix.studio

    monkeypatch.delattr(flightmix.studio, "serve", raising=False)
    monkeypatch.delitem(sys.modules, "flightmix.studio._server", raising=False)
    for name in [n for n in sys.modules if n.split(".")[0] in ("starlette", "uvicorn")]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "starlette", None)
    assert main(["studio", str(tmp_path), "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err == (
        "flightmix: error: flightmix studio needs the studio extra: "
        "pip install 'flightmix[studio]'\n"
    )


def test_without_a_display_the_studio_says_to_open_the_address(tmp_path: Path) -> None:
    if not sys.platform.startswith("linux"):
        pytest.skip("the display check is Linux's")
    env = {k: v for k, v in ENV.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.Popen(
        [sys.executable, "-m", "flightmix", "studio", str(tmp_path), "--port", "0"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    assert proc.stdout is not None
    url = proc.stdout.readline().removeprefix("flightmix studio: ").strip()
    code, err = stop(proc, signal.SIGTERM)
    assert code == 0
    assert err == f"flightmix: note: no display to open a browser on; open {url} in one\n"
