"""What ``fuzz.py --scale 0.1 --seed 1`` found on 2026-12-20 (issue 14), one test per class.

Each input is rebuilt here, small, from the example files (the fuzzer's originals are up to 50 MB):
before the fixes each ended in a traceback, a hang, a memory blow-up, a Python warning or an
error of more than one line.
"""

from __future__ import annotations

import contextlib
import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import flightmix
from flightmix.cli import main
from flightmix.errors import (
    AirframeError,
    ArgumentTypeError,
    CommandFileError,
    FlightmixError,
    OutputPathError,
    OutputWriteError,
    ParamError,
    one_line,
)

ROOT = Path(__file__).resolve().parents[1]
QUAD = ROOT / "examples" / "params" / "quad_x.yaml"
AIRFRAMES = ROOT / "examples" / "airframes"


def _only_error(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's refusals
        code = int(exc.code or 0)
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("flightmix: error: "), err
    return err


# -- errors are one printable line, whatever they quote -------------------------------------
def test_every_flightmix_error_is_one_line_at_the_source() -> None:
    err = ParamError("a\nb.yaml:13: PRIMARY_MIXER\nSECOND LINE: type 7 is not a type")
    assert str(err) == "a\\nb.yaml:13: PRIMARY_MIXER\\nSECOND LINE: type 7 is not a type"
    assert len(str(ParamError("x" * 50_000))) <= 1000


def test_a_key_with_a_newline_is_quoted(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    af = tmp_path / "af.yaml"
    text = (AIRFRAMES / "quad_x.yaml").read_text()
    assert "  - {output: 0," in text
    af.write_text(text.replace("  - {output: 0,", '  - {"a\\nb": .inf, output: 0,', 1))
    with pytest.raises(AirframeError) as info:
        flightmix.load_airframe(af)
    assert "\n" not in str(info.value) and "a\\nb" in str(info.value)
    _only_error(["design", str(af)], capsys)


def test_a_type_code_of_5000_digits_is_a_finding(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    p = tmp_path / "p.yaml"
    p.write_text(
        QUAD.read_text().replace(
            "PRI_MIXER_4_3, type: 9,", "PRI_MIXER_4_3, type: " + "9" * 5000 + ","
        )
    )
    assert main(["check", str(p)]) == 1
    out = capsys.readouterr().out
    assert "param-bad-entry" in out and "set type: 9 (REAL32)" in out
    with pytest.raises(ParamError, match="type must be 6"):
        flightmix.load_params(p)


def test_twenty_thousand_unknown_names_are_checked_not_searched(tmp_path: Path) -> None:
    """A file of 20,000 unknown names took minutes (a "did you mean" search per name, and the
    pure-Python YAML parser); now the first 100 get a suggestion and the rest are listed."""
    p = tmp_path / "many.yaml"
    p.write_text("".join(f"- {{name: UNKNOWN_{i}, type: 9, value: {i}}}\n" for i in range(20_000)))
    report = flightmix.check_file(p)
    unknown = [f for f in report.findings if f.rule == "param-unknown"]
    assert len(unknown) == 20_000
    assert sum("did you mean" in f.message for f in unknown) <= 100
    assert len(flightmix.load_params(p).unknown_names()) == 20_000


# -- airframe values no airframe has ---------------------------------------------------------
@pytest.mark.parametrize(
    ("example", "field", "value"),
    [
        ("quad_x.yaml", "mass_kg: 1.6", "mass_kg: 1.0e+300"),
        ("quad_x.yaml", "ct: 0.11", "ct: 1.0e+300"),
        ("quad_x.yaml", "mass_kg: 1.6", "mass_kg: 5.0e-324"),
        ("roscopter_multirotor_frame_config.yaml", "prop_ct: ", "prop_ct: 1.0e+300 #"),
    ],
)
def test_airframe_numbers_out_of_any_physical_range_are_refused_at_their_field(
    example: str, field: str, value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    text = (AIRFRAMES / example).read_text()
    assert field in text
    af = tmp_path / example
    af.write_text(text.replace(field, value, 1))
    with pytest.raises(AirframeError, match="expected a number between 1e-09 and 1e"):
        flightmix.load_airframe(af)
    for extra in ([], ["--normalised"], ["--json"]):
        _only_error(["design", str(af), *extra], capsys)
    _only_error(["check", str(QUAD), "--airframe", str(af)], capsys)


def test_extreme_motor_parameters_give_no_python_warning() -> None:
    params = flightmix.load_params(QUAD).updated(
        {"USE_MOTOR_PARAM": 1, "PRIMARY_MIXER": 11, "MOTOR_RESISTANCE": 3.4028234e38,
         "PROP_DIAMETER": 1e-38, "PROP_CT": 1.0, "MOTOR_KV": 1.0, "BATT_VOLT_MAX": 0.5}
    )  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        flightmix.Mixer(params).mix([0, 0, -0.5, 0, 0, 0])
        flightmix.check_params(params)


# -- arguments -------------------------------------------------------------------------------------
@pytest.mark.parametrize("command", ["mix", "params"])
def test_an_option_given_as_two_dashes(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    extra = ["--u=0,0,0,0,0,0"] if command == "mix" else ["-o", "x.yaml"]
    err = _only_error([command, "--mixer=--", *extra], capsys)
    assert "unknown mixer '--'" in err


def test_notes_before_an_error_are_not_printed(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``params --secondary vtail`` prints a note; when writing then fails, the error is the one
    line (it was the note, then the error)."""
    out = tmp_path / ("a" * 300 + ".yaml")
    err = _only_error(["params", "--mixer=2", "--secondary=10", f"-o={out}"], capsys)
    assert "cannot write: File name too long" in err


def test_ctrl_c_while_the_command_line_loads_is_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import flightmix.cli as cli

    def interrupted(argv: object = ()) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "build_parser", interrupted)
    assert main(["show", "quad_x"]) == 130
    assert capsys.readouterr().err == "flightmix: interrupted\n"


def _save(path: object) -> None:
    flightmix.save_params(flightmix.load_params(QUAD), path)  # type: ignore[arg-type]


# -- the Python API given the wrong things --------------------------------------------------------
@pytest.mark.parametrize(
    ("call", "error"),
    [
        (lambda: flightmix.load_params("a\x00b"), ParamError),
        (lambda: flightmix.load_airframe("\x00"), AirframeError),
        (lambda: flightmix.check_file("\x00"), FlightmixError),
        (lambda: _save(None), ArgumentTypeError),
        (lambda: _save("/tmp/a\x00b"), OutputPathError),
        (lambda: _save("/tmp/" + "x" * 5000), OutputWriteError),
        (lambda: flightmix.ParamSet.from_mapping({("a",): 1}), ParamError),
        (lambda: flightmix.ParamSet.from_mapping({None: 1}), ParamError),
        (lambda: flightmix.Mixer({("a",): 2}), ParamError),
        (lambda: flightmix.Mixer({"PRIMARY_MIXER": 2}).mix([0] * 6, aux=5), ArgumentTypeError),  # type: ignore[arg-type]
        (lambda: flightmix.check_params({1: 2}), ArgumentTypeError),  # type: ignore[dict-item]
    ],
)  # fmt: skip
def test_api_refuses_wrong_arguments_with_its_own_errors(call: object, error: type) -> None:
    with pytest.raises(error) as info:
        call()  # type: ignore[operator]
    assert isinstance(info.value, FlightmixError) and "\n" not in str(info.value)


def test_a_failed_write_is_an_oserror_and_a_flightmix_error(tmp_path: Path) -> None:
    with pytest.raises(OSError) as info:
        flightmix.save_params(flightmix.load_params(QUAD), tmp_path / "no" / "x.yaml")
    assert isinstance(info.value, OutputWriteError) and "cannot write" in str(info.value)


# -- special files ---------------------------------------------------------------------------------
def test_command_logs_that_never_end_are_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    for path in (fifo, Path("/dev/zero"), Path("/dev/urandom")):
        argv = [
            "mix",
            "--mixer",
            "quad_x",
            "--input",
            str(path),
            "--output",
            str(tmp_path / "o.csv"),
        ]
        err = _only_error(argv, capsys)
        assert "not a regular file" in err
    assert sorted(os.listdir(tmp_path)) == ["fifo.csv"]
    with pytest.raises(CommandFileError, match="not a regular file"):
        flightmix.logs._commands.read_commands(fifo)  # type: ignore[attr-defined]


def test_plot_names_files_it_cannot_draw_in_text(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("matplotlib")
    for name in (os.fsdecode(b"bad\xff\xfe.yaml"), "esc\x1b[31m.yaml", "a\nb.yaml"):
        src = tmp_path / name
        src.write_bytes(QUAD.read_bytes())
        out = tmp_path / "out.png"
        with warnings.catch_warnings():
            warnings.simplefilter("error")  # matplotlib: "Glyph 27 missing from font"
            assert main(["plot", str(src), "-o", str(out), "--force"]) == 0
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and one_line(name) in err, err
    long_name = tmp_path / ("y" * 300 + ".yaml")
    assert "File name too long" in _only_error(["plot", str(long_name), "-o", "x.png"], capsys)


def test_outputs_being_written_have_no_name_until_complete(tmp_path: Path) -> None:
    """A SIGKILL while writing left a hidden temporary file as large as the output beside it;
    on Linux the file being written now has no name (O_TMPFILE) until it is complete."""
    from flightmix.atomic import atomic_output

    if not hasattr(os, "O_TMPFILE"):
        pytest.skip("no O_TMPFILE here")
    target = tmp_path / "out.csv"
    with atomic_output(target) as f:
        f.write("a,b\n" * 1000)
        f.flush()
        assert os.listdir(tmp_path) == []
    assert os.listdir(tmp_path) == ["out.csv"] and target.read_text() == "a,b\n" * 1000


# -- issue 13, items 5 and 6: what a newcomer reads ------------------------------------------
def test_mix_says_which_mixer_the_override_selects(capsys: pytest.CaptureFixture[str]) -> None:
    cases = [
        ("none", "secondary", "secondary"),
        ("attitude", "secondary", "primary"),
        ("throttle", "primary", "secondary"),
        ("both", "primary", "primary"),
    ]
    for override, force, torque in cases:
        assert (
            main(["mix", "--mixer", "quad_x", "--u", "0,0,-0.5,0,0,0", "--override", override]) == 0
        )
        last = capsys.readouterr().out.splitlines()[-1]
        assert last.startswith(
            f"override {override}: Fx..Fz from the {force} mixer, Qx..Qz from the {torque}"
        )
        assert ("--override both" in last) == (override != "both")


def test_aux_aimed_at_a_mixer_output_is_warned(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["mix", "--mixer", "quad_x", "--u", "0,0,-0.5,0,0,0"]
    assert main([*argv, "--aux", "0:servo:0.5", "--aux", "5:servo:0.5"]) == 0
    err = capsys.readouterr().err
    assert "--aux 0: output 0 is driven by the mixer (motor)" in err and "--aux 5" not in err


def test_design_without_output_says_nothing_was_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["design", str(AIRFRAMES / "quad_x.yaml")]) == 0
    assert "nothing written: give -o FILE" in capsys.readouterr().err
    assert main(["design", str(AIRFRAMES / "quad_x.yaml"), "-o", str(tmp_path / "q.yaml")]) == 0
    assert "nothing written" not in capsys.readouterr().err


def test_messages_do_not_name_internal_labels(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    vtail = flightmix.load_params(ROOT / "examples" / "params" / "vtail-board.yaml")
    findings = flightmix.check_params(vtail.updated({"SECONDARY_MIXER": 10}))
    assert any(f.rule == "secondary-vtail-inverted" for f in findings)
    assert not any("quirk" in f.message or "quirk" in f.fix for f in findings)
    err = _only_error(
        ["design", str(AIRFRAMES / "quad_x.yaml"), "--secondary", "--merge", str(QUAD),
         "-o", str(tmp_path / "m.yaml")],
        capsys,
    )  # fmt: skip
    assert "never loads the motor constants" in err and "quirk" not in err


def test_python_callers_are_told_force_true(tmp_path: Path) -> None:
    target = tmp_path / "p.yaml"
    flightmix.save_params(flightmix.load_params(QUAD), target)
    with pytest.raises(FileExistsError, match="exists; pass force=True to overwrite"):
        flightmix.save_params(flightmix.load_params(QUAD), target)


def test_an_airframe_that_cannot_be_read_says_why(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """It said "no such file, and not a canned layout" for a link loop or a file on the way."""
    (tmp_path / "afile").write_text("x")
    os.symlink("loop_b.yaml", tmp_path / "loop_a.yaml")
    os.symlink("loop_a.yaml", tmp_path / "loop_b.yaml")
    cases = {
        "afile/sub.yaml": "Not a directory",
        "loop_a.yaml": "Too many levels of symbolic links",
    }
    for name, reason in cases.items():
        path = str(tmp_path / name)
        err = _only_error(["check", str(QUAD), "--airframe", path], capsys)
        assert f"{path}: cannot read: {reason}" in err, err
        pytest.importorskip("matplotlib")
        err = _only_error(["plot", path, "-o", str(tmp_path / "o.png")], capsys)
        assert f"{path}: cannot read: {reason}" in err, err
    err = _only_error(["check", str(QUAD), "--airframe", str(tmp_path / "none.yaml")], capsys)
    assert "no such file, and not a canned layout" in err


def test_a_swallowed_ctrl_c_still_interrupts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """The fuzzer's kill test: Ctrl-C while numba compiled a kernel raised KeyboardInterrupt
    inside a ctypes callback, which only printed it; the run went on, wrote its output and
    exited 0. Now the output is not put in place and the exit is 130, with one line."""
    import signal

    import flightmix.cli._show as show
    from flightmix.atomic import write_text_atomic

    out = tmp_path / "out.csv"

    def run_swallowing(args: object) -> int:
        handler = signal.getsignal(signal.SIGINT)
        with contextlib.suppress(KeyboardInterrupt):  # what ctypes does with it
            handler(signal.SIGINT, None)  # type: ignore[operator,misc]
        write_text_atomic(out, "a,b\n")  # refuses to put the output in place
        return 0

    monkeypatch.setattr(show, "run", run_swallowing)
    code = main(["show", "quad_x"])
    err = capsys.readouterr().err
    assert code == 130 and err == "flightmix: interrupted\n", err
    assert not out.exists() and os.listdir(tmp_path) == []


def test_a_large_malformed_file_is_refused_at_its_line(tmp_path: Path) -> None:
    """Files over 64 kB go through libyaml's parser (the Python one took minutes on a few MB);
    what it refuses is named at its line, not parsed a second time."""
    from flightmix.yamlnodes import FAST_PARSE_CHARS

    body = "".join(f"- {{name: UNKNOWN_{i}, type: 9, value: {i}}}\n" for i in range(4000))
    assert len(body) > FAST_PARSE_CHARS
    p = tmp_path / "big.yaml"
    p.write_text(body + "- {name: X, type: 9, value: [\n")
    with pytest.raises(ParamError, match=r"big.yaml:4002: malformed YAML: "):
        flightmix.load_params(p)
    p.write_text(body + "- &a [*a]\n")
    with pytest.raises(
        ParamError, match=r"big.yaml:4001: malformed YAML: alias \*a refers to itself"
    ):
        flightmix.load_params(p)


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.mix([0, 0, -0.5, 0, 0, 0], aux={4: ("servo", 10**400)}),
        lambda m: m.mix_batch([[0, 0, -0.5, 0, 0, 0]], battery_voltage=np.array(["a"])),
    ],
)  # fmt: skip
def test_seed_2_api_values(call: object) -> None:
    """What ``fuzz.py --scale 0.1 --seed 2`` found: an aux value of 400 digits (OverflowError)
    and per-row battery voltages that are text (ValueError from numpy)."""
    with pytest.raises(FlightmixError) as info:
        call(flightmix.Mixer({"PRIMARY_MIXER": 2}))  # type: ignore[operator]
    assert "\n" not in str(info.value)


def test_json_output_is_always_json(capsys: pytest.CaptureFixture[str]) -> None:
    """``--json`` never prints NaN or Infinity: such a number is null, and stderr names it."""
    import json

    from flightmix.cli._common import dumps_json

    text = dumps_json({"a": [1.5, float("nan")], "b": {"c": float("-inf")}, "d": [{"e": 2}]})
    assert json.loads(text) == {"a": [1.5, None], "b": {"c": None}, "d": [{"e": 2}]}
    assert "NaN" not in text and "Infinity" not in text
    err = capsys.readouterr().err
    assert err == "flightmix: warning: --json: not a finite number, written as null: a[1], b.c\n"


def test_design_says_what_check_would_say_of_its_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "q.yaml"
    assert main(["design", str(AIRFRAMES / "quad_x.yaml"), "-o", str(out)]) == 0
    assert "check:" not in capsys.readouterr().err  # its own file passes
    argv = ["design", str(AIRFRAMES / "quad_x.yaml"), "--set", "FAILSAFE_THR=-1"]
    assert main(argv) == 0
    assert "flightmix: warning: check: error failsafe-throttle: " in capsys.readouterr().err


def test_design_prints_each_warning_once(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    saved = tmp_path / "saved.yaml"
    assert main(["params", "--mixer", "quad_x", "-o", str(saved)]) == 0
    capsys.readouterr()
    argv = ["design", str(AIRFRAMES / "quad_x.yaml"), "--secondary", "--normalised"]
    assert main([*argv, "--merge", str(saved), "-o", str(tmp_path / "m.yaml")]) == 0
    out, err = capsys.readouterr()
    assert "secondary mixer: the firmware uses" not in out
    assert err.count("secondary mixer: the firmware uses") == 1
    assert "use --merge" not in err and "checked against the primary of the --merge file" in err
    assert main(argv) == 0
    assert "use --merge with the board's saved parameters" in capsys.readouterr().err
