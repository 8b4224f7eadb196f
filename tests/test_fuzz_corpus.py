"""The regression corpus of issues 13 and 14 (``tests/data/fuzz/``), and the file-reading limits.

Every file in the corpus once ended in a traceback, a hang or a blow-up; each command that reads
it must now refuse it with exit 2 and exactly one line on stderr.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from flightmix.cli import main
from flightmix.errors import AirframeError, FlightmixError, ParamFileError
from flightmix.textio import MAX_FILE_BYTES, read_text
from flightmix.yamlnodes import MAX_ALIAS_NODES, MAX_DEPTH, compose

CORPUS = sorted((Path(__file__).parent / "data" / "fuzz").glob("*.yaml"))


def _one_line_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("flightmix: error: "), err
    return lines[0]


def test_the_corpus_is_there() -> None:
    assert len(CORPUS) >= 7


@pytest.mark.parametrize("command", ["show", "check", "design"])
@pytest.mark.parametrize("path", CORPUS, ids=[p.name for p in CORPUS])
def test_corpus_is_refused_in_one_line(
    path: Path, command: str, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line_error([command, str(path)], capsys)
    assert str(path) in line


@pytest.mark.parametrize(
    "name", ["self-alias.yaml", "deep-5000.yaml", "alias-bomb.yaml", "empty.yaml"]
)
def test_plot_decides_what_a_file_is_with_the_same_reader(
    name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = Path(__file__).parent / "data" / "fuzz" / name
    _one_line_error(["plot", str(path), "-o", str(tmp_path / "o.png")], capsys)
    assert not (tmp_path / "o.png").exists()


@pytest.mark.parametrize(
    ("text", "problem"),
    [
        ("description: &d [*d]\n", ":1: malformed YAML: alias *d refers to itself"),
        ("a: &a {b: *a}\n", ":1: malformed YAML: alias *a refers to itself"),
        ("x: " + "[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "nested more than 64 levels"),
        ("x: " + "9" * 5000, ":1: malformed YAML: an integer of 5000 characters"),
    ],
)
def test_compose_refuses_what_readers_cannot_walk(text: str, problem: str) -> None:
    with pytest.raises(AirframeError) as info:
        compose(text, "f.yaml", AirframeError)
    assert problem in str(info.value)
    assert str(info.value).startswith("f.yaml")


def test_compose_counts_expanded_aliases() -> None:
    ok = "a: &a [" + ", ".join(["1"] * 50) + "]\nb: [" + ", ".join(["*a"] * 10) + "]\n"
    assert compose(ok, "f.yaml", AirframeError) is not None  # sharing a block is fine
    bomb = "a: &a [" + ", ".join(["1"] * 100) + "]\nb: [" + ", ".join(["*a"] * 200) + "]\n"
    with pytest.raises(AirframeError, match=f"f.yaml:2: .*more than {MAX_ALIAS_NODES} nodes"):
        compose(bomb, "f.yaml", AirframeError)


def test_compose_keeps_long_integers_for_readers_that_judge_them() -> None:
    assert compose("x: " + "9" * 5000, "f.yaml", AirframeError, max_int_digits=None) is not None


def test_read_text_refuses_what_is_not_a_regular_file(tmp_path: Path) -> None:
    with pytest.raises(ParamFileError, match=r"cannot read: is a directory$"):
        read_text(tmp_path, ParamFileError)
    with pytest.raises(ParamFileError, match=r"/dev/zero: cannot read: not a regular file"):
        read_text("/dev/zero", ParamFileError)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # nobody writes: reading it would hang
    with pytest.raises(ParamFileError, match=r"fifo: cannot read: not a regular file \(a FIFO\)"):
        read_text(fifo, ParamFileError)


def test_read_text_states_its_size_limit(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * (MAX_FILE_BYTES + 1))
    with pytest.raises(ParamFileError, match=r"big.yaml: cannot read: larger than 4 MB"):
        read_text(big, ParamFileError)


def test_read_text_refuses_an_empty_file_unless_allowed(tmp_path: Path) -> None:
    empty = tmp_path / "e.yaml"
    empty.write_text(" \n\n")
    with pytest.raises(FlightmixError, match=r"e.yaml: the file is empty$"):
        read_text(empty, ParamFileError)
    assert read_text(empty, ParamFileError, allow_empty=True)[1] == " \n\n"


@pytest.mark.parametrize("command", ["show", "check", "design"])
def test_special_files_are_refused_at_once(
    command: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert "not a regular file (a FIFO)" in _one_line_error([command, str(fifo)], capsys)
    assert "is a directory" in _one_line_error([command, str(tmp_path)], capsys)


# -- the command line's one-line messages (issue 13 item 5, issue 14 item 1) -------------------
def test_argument_errors_start_with_flightmix_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["sim"])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("flightmix: error: sim: ") and err.count("\n") == 1


def test_errors_quote_newlines_and_clip_long_text(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line_error(["show", str(tmp_path / "a\nb.yaml")], capsys)
    assert "a\\nb.yaml" in line
    long_name = str(tmp_path / ("x" * 5000 + ".yaml"))
    line = _one_line_error(["show", long_name], capsys)
    assert len(line) < 500 and line.endswith(": cannot read: File name too long")


def test_names_that_are_not_utf8_are_escaped(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = os.fsdecode(os.fsencode(str(tmp_path)) + b"/bad\xff.yaml")
    line = _one_line_error(["show", name], capsys)
    assert "bad\\xff.yaml" in line
    line.encode("utf-8")  # printable on any terminal


def test_a_lone_surrogate_in_a_parameter_name_is_printed_escaped(tmp_path: Path) -> None:
    import subprocess
    import sys

    path = tmp_path / "s.yaml"
    path.write_text(
        '- {name: "\\ud800", type: 6, value: 1}\n- {name: PRIMARY_MIXER, type: 6, value: 2}\n'
    )
    run = subprocess.run(
        [sys.executable, "-m", "flightmix", "check", str(path)],
        capture_output=True,
        check=False,
        env={**os.environ, "PYTHONIOENCODING": "utf-8"},
    )
    assert b"Traceback" not in run.stderr, run.stderr
    assert b"\\ud800" in run.stdout


def test_a_broken_pipe_exits_quietly() -> None:
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "flightmix", "show", "octo_x"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()  # like `| head -1`
    err = proc.stderr.read()
    assert proc.wait() == 0
    assert err == b""


def test_command_csv_errors_speak_like_the_parameter_reader(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from flightmix.errors import CommandFileError
    from flightmix.logs._commands import read_commands

    with pytest.raises(CommandFileError) as info:
        read_commands(tmp_path / "none.csv")
    assert str(info.value).endswith("none.csv: cannot read: No such file or directory")
    bad = tmp_path / "bad.csv"
    bad.write_bytes(b"Fx,Fy,Fz,Qx,Qy,Qz\n0,0,0,0,0,0\n0,\xff\n")
    with pytest.raises(CommandFileError, match=r"bad.csv:3: cannot read: not UTF-8 text \(byte 2 "):
        read_commands(bad)
    bad.write_bytes(b"Fx,\xff\n")
    with pytest.raises(
        CommandFileError, match=r"bad.csv:1: cannot read: not UTF-8 text \(byte 3\)"
    ):
        read_commands(bad)
    for special in ("/dev/zero", "/dev/null"):  # a device: refused at once, not read forever
        with pytest.raises(CommandFileError, match="not a regular file"):
            read_commands(special)
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    with pytest.raises(CommandFileError, match=r"not a regular file \(a FIFO\)"):
        read_commands(fifo)
    long_line = tmp_path / "long.csv"
    long_line.write_bytes(b"Fx,Fy,Fz,Qx,Qy,Qz\n" + b"0" * (9 << 20))
    with pytest.raises(CommandFileError, match=r"long.csv:2: a line longer than"):
        read_commands(long_line)


# -- mix: refusals before any work (issue 13 item 5) -------------------------------------------
def _commands_csv(tmp_path: Path) -> Path:
    path = tmp_path / "c.csv"
    path.write_text("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,0.5,0,0,0\n")
    return path


def test_mix_without_a_command_is_refused(capsys: pytest.CaptureFixture[str]) -> None:
    line = _one_line_error(["mix", "--mixer", "quad_x"], capsys)
    assert "give --u" in line and "--input" in line


@pytest.mark.parametrize("volts", ["-3", "-0.1", "nan", "inf"])
def test_mix_refuses_a_battery_that_is_negative_or_not_finite(
    volts: str, capsys: pytest.CaptureFixture[str]
) -> None:
    line = _one_line_error(
        ["mix", "--mixer", "quad_x", "--u", "0,0,0.5,0,0,0", f"--battery={volts}"], capsys
    )
    assert "--battery: expected a voltage of 0 or more" in line


def test_mix_refuses_to_write_its_input_even_with_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _commands_csv(tmp_path)
    before = path.read_bytes()
    argv = ["mix", "--mixer", "quad_x", "--input", str(path), "--output", str(path), "--force"]
    assert "are the same file" in _one_line_error(argv, capsys)
    assert path.read_bytes() == before


def test_mix_says_at_once_that_the_output_is_a_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = _commands_csv(tmp_path)
    argv = ["mix", "--mixer", "quad_x", "--input", str(path), "--output", str(tmp_path)]
    assert _one_line_error(argv, capsys).endswith(f"--output {tmp_path}: is a directory")
