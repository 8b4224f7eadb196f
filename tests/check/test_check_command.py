"""``flightmix check`` on the command line: exit codes, the findings table, JSON, colours."""

from __future__ import annotations

import io
import json
import re
from pathlib import Path

import pytest
from check_helpers import GOOD, Entries, sets

from flightmix.check import check_file
from flightmix.check._render import render_text, summary_line, use_colour
from flightmix.cli import main

QUAD = GOOD["quad_x"][0]
ANSI = re.compile(r"\033\[[0-9;]*m")


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _faulty(tmp_path: Path, **values: object) -> Path:
    entries = Entries.read(QUAD)
    sets(**values)(entries)
    return entries.write(tmp_path / "faulty.yaml")


def test_a_good_file_exits_0(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "check", str(QUAD), "--airframe", "quad_x")
    assert code == 0, out + err
    assert err == ""
    lines = out.splitlines()
    assert lines[0] == f"{QUAD} (board varmint, airframe quad_x)"
    assert lines[-1] == "0 errors, 0 warnings, 0 info: no errors, no warnings"
    assert lines[1] == "no findings"


def test_an_error_exits_1_and_warnings_alone_exit_0(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, out, _ = run(capsys, "check", str(_faulty(tmp_path, PRIMARY_MIXER=12)))
    assert code == 1
    assert re.search(r"^error\s+primary-invalid\s+3\s+PRIMARY_MIXER = 12 ", out, re.M)
    assert "fix the errors before arming" in out
    warned = _faulty(tmp_path, PRI_MIXER_3_0=0.5)  # a warning only
    code, out, _ = run(capsys, "check", str(warned))
    assert code == 0
    assert "mixer-values-overwritten" in out and "review the warnings" in out


@pytest.mark.parametrize(
    ("content", "argv", "needle"),
    [
        ("- {name: PRIMARY_MIXER, type: 6, value: 2\n", [], "malformed YAML"),
        ("PRIMARY_MIXER: 2\n", [], "not a parameter file"),
        (None, ["--airframe", "no_such_layout"], "no such file"),
        (None, ["--airframe", "esc_calibration"], "not an airframe"),
    ],
)
def test_bad_input_exits_2_with_one_line(
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    content: str | None,
    argv: list[str],
    needle: str,
) -> None:
    path = QUAD
    if content is not None:
        path = tmp_path / "bad.yaml"
        path.write_text(content)
    code, out, err = run(capsys, "check", str(path), *argv)
    assert code == 2
    assert out == ""
    assert len(err.splitlines()) == 1 and err.startswith("flightmix: error: ")
    assert needle in err


def test_a_missing_file_and_an_unknown_board_exit_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, _, err = run(capsys, "check", str(tmp_path / "nope.yaml"))
    assert code == 2 and "cannot read" in err
    with pytest.raises(SystemExit) as exc:
        main(["check", str(QUAD), "--board", "naze32"])
    assert exc.value.code == 2
    assert "naze32" in capsys.readouterr().err


def test_an_airframe_file_is_accepted(capsys: pytest.CaptureFixture[str]) -> None:
    path, airframe = GOOD["quad_normalised"]
    code, out, err = run(capsys, "check", str(path), "--airframe", airframe)
    assert code == 0, out + err
    assert "airframe quad-x" in out.splitlines()[0]


def test_json_has_the_same_findings_as_the_table(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = _faulty(tmp_path, FAILSAFE_THR=-1, PRI_MIXER_PWM_0=0, RC_F_AXIS=0)
    code, out, _ = run(capsys, "check", str(path), "--json")
    assert code == 1
    data = json.loads(out)
    assert set(data) == {"source", "board", "airframe", "summary", "findings"}
    assert data["board"] == "varmint" and data["airframe"] is None
    assert data["source"] == str(path)
    findings = data["findings"]
    assert data["summary"]["error"] == sum(f["severity"] == "error" for f in findings) >= 2
    for f in findings:
        assert set(f) == {"rule", "severity", "message", "fix", "params", "line"}
    code, text, _ = run(capsys, "check", str(path))
    assert code == 1
    rows = text.splitlines()[1:-1]
    assert len(rows) == len(findings)
    for row, f in zip(rows, findings, strict=True):
        assert row.split()[:2] == [f["severity"], f["rule"]]
        assert row.endswith(f"{f['message']}; {f['fix']}")
        assert row.split()[2] == (str(f["line"]) if f["line"] else "-")


def test_colours_only_when_asked(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    report = check_file(_faulty(tmp_path, PRIMARY_MIXER=12))
    plain = render_text(report)
    coloured = render_text(report, colour=True)
    assert not ANSI.search(plain)
    assert ANSI.search(coloured)
    assert ANSI.sub("", coloured) == plain

    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    monkeypatch.delenv("NO_COLOR", raising=False)
    assert use_colour(Tty()) and not use_colour(io.StringIO())
    monkeypatch.setenv("NO_COLOR", "1")
    assert not use_colour(Tty())


def test_summary_line_counts() -> None:
    report = check_file(QUAD)
    assert summary_line(report) == "0 errors, 0 warnings, 0 info: no errors, no warnings"


def test_board_option_changes_the_verdict(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    entries = Entries.read(GOOD["quad_normalised"][0])
    entries.set_m(2, 9, -1.0)
    path = entries.write(tmp_path / "col9.yaml")
    assert run(capsys, "check", str(path), "--board", "varmint")[0] == 0
    code, out, _ = run(capsys, "check", str(path), "--board", "pixracer-pro")
    assert code == 1 and "output-not-on-board" in out
