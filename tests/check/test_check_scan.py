"""The lenient scan of parameter files: what rosflight_io would accept, and what it would skip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flightmix.check import CheckInputError, scan_file, scan_text
from flightmix.check._scan import LEGACY_NAMES, close_names
from flightmix.errors import FlightmixError, ParamFileError
from flightmix.params import loads_params
from flightmix.params._schema import SCHEMA


def _rules(text: str) -> list[tuple[str, int | None]]:
    return [(f.rule, f.line) for f in scan_text(text, "p.yaml").findings]


def test_accepted_entries_keep_their_values_types_and_lines() -> None:
    text = (
        "# a comment\n"
        "- {name: PRIMARY_MIXER, type: 6, value: 2}\n"
        "- name: MOTOR_IDLE_THR\n"
        "  type: 9\n"
        "  value: 0.15\n"
    )
    result = scan_text(text, "p.yaml")
    assert result.findings == ()
    assert set(result.params) == {"PRIMARY_MIXER", "MOTOR_IDLE_THR"}
    assert result.params["PRIMARY_MIXER"] == 2
    assert result.params["MOTOR_IDLE_THR"] == float(np.float32(0.15))
    assert dict(result.params.lines) == {"PRIMARY_MIXER": 2, "MOTOR_IDLE_THR": 3}
    assert result.params.source == "p.yaml"
    assert result.names == {"PRIMARY_MIXER", "MOTOR_IDLE_THR"}


def test_the_strict_loader_refuses_what_the_scan_reports() -> None:
    text = "- {name: PRIMARY_MIXER, type: 9, value: 2}\n"
    with pytest.raises(ParamFileError):
        loads_params(text)
    assert _rules(text) == [("param-type-mismatch", 1)]
    assert "PRIMARY_MIXER" not in scan_text(text).params


def test_duplicates_name_every_line_and_the_last_wins() -> None:
    text = (
        "- {name: RC_F_AXIS, type: 6, value: 0}\n"
        "- {name: PRIMARY_MIXER, type: 6, value: 2}\n"
        "- {name: RC_F_AXIS, type: 6, value: 2}\n"
    )
    result = scan_text(text, "p.yaml")
    (dup,) = result.findings
    assert dup.rule == "param-duplicate" and dup.line == 3
    assert "lines 1 (0), 3 (2)" in dup.message and "line 3, wins" in dup.message
    assert result.params["RC_F_AXIS"] == 2
    assert result.params.lines["RC_F_AXIS"] == 3


def test_a_skipped_later_duplicate_leaves_the_earlier_value() -> None:
    text = "- {name: RC_F_AXIS, type: 6, value: 0}\n- {name: RC_F_AXIS, type: 9, value: 2}\n"
    result = scan_text(text)
    assert [f.rule for f in result.findings] == ["param-type-mismatch", "param-duplicate"]
    assert result.params["RC_F_AXIS"] == 0
    assert "line 1 wins" in result.findings[1].message


@pytest.mark.parametrize(
    ("line", "rule"),
    [
        ("- {name: PRIMARY_MIXR, type: 6, value: 2}", "param-unknown"),
        ("- {name: primary_mixer, type: 6, value: 2}", "param-unknown"),
        ("- {name: MIXER, type: 6, value: 2}", "param-legacy-name"),
        ("- {name: STRM_IMU, type: 6, value: 100}", "param-legacy-name"),
        ("- {name: MOTOR_MIN_PWM, type: 6, value: 1000}", "param-legacy-name"),
        ("- {name: PRIMARY_MIXER_ID_X, type: 6, value: 2}", "param-name-too-long"),
        ("- {name: PRIMARY_MIXER, type: 4, value: 2}", "param-type-mismatch"),
        ("- {name: PRIMARY_MIXER, type: 6, value: 2.5}", "param-bad-value"),
        ("- {name: PRIMARY_MIXER, type: 6, value: 99999999999}", "param-bad-value"),
        ("- {name: MOTOR_IDLE_THR, type: 9, value: abc}", "param-bad-value"),
        ("- {name: MOTOR_IDLE_THR, type: 9, value: 1e39}", "param-bad-value"),
        ("- {name: MOTOR_IDLE_THR, type: 9, value: .inf}", "param-bad-value"),
        ("- {name: PRI_MIXER_2_0, type: 9, value: .nan}", "matrix-not-finite"),
        ("- {name: SEC_MIXER_3_1, type: 9, value: -.inf}", "matrix-not-finite"),
        ("- {name: MOTOR_IDLE_THR, type: 9, value: [1]}", "param-bad-value"),
        ("- {name: MOTOR_IDLE_THR, type: 9}", "param-bad-entry"),
        ("- {name: MOTOR_IDLE_THR, type: 9, value: 1, unit: s}", "param-bad-entry"),
        ("- {name: 12, type: 9, value: 1}", "param-bad-entry"),
        ("- {name: MOTOR_IDLE_THR, type: x, value: 1}", "param-bad-entry"),
        ("- just text", "param-bad-entry"),
    ],
)
def test_each_problem_with_an_entry_is_a_finding(line: str, rule: str) -> None:
    text = "- {name: PRIMARY_MIXER, type: 6, value: 2}\n" + line + "\n"
    if line.startswith("- {name: PRIMARY_MIXER"):
        text = line + "\n"
    result = scan_text(text, "p.yaml")
    assert [f.rule for f in result.findings] == [rule], result.findings
    f = result.findings[0]
    assert f.line == text.splitlines().index(line) + 1
    assert f.fix
    assert not result.params.keys() - SCHEMA.keys()


def test_unknown_names_suggest_the_closest_board_names() -> None:
    (f,) = scan_text("- {name: MOTOR_IDLE_THRS, type: 9, value: 0.1}").findings
    assert "did you mean MOTOR_IDLE_THR" in f.message
    assert f.fix == "rename it to MOTOR_IDLE_THR"
    assert close_names("primary_mixer") == ["PRIMARY_MIXER"]
    assert close_names("QQQQQQ") == []


def test_legacy_names_are_not_board_names_and_name_their_replacement() -> None:
    assert not set(LEGACY_NAMES) & set(SCHEMA)
    for name, new in LEGACY_NAMES.items():
        if new is not None and ".." not in new:
            assert new in SCHEMA, (name, new)
    (f,) = scan_text("- {name: AIL_REV, type: 6, value: 1}").findings
    assert "REV_AILERON" in f.message and f.fix == "use REV_AILERON"


@pytest.mark.parametrize(
    "text",
    [
        "- {name: PRIMARY_MIXER, type: 6, value: 2\n",  # unclosed flow mapping
        "key: [1, 2\n",
        "PRIMARY_MIXER: 2\n",  # a mapping, not a list
        "just a sentence\n",
        "- 1\n- 2\n",  # a list, but of no entries at all
        "- [PRIMARY_MIXER, 6, 2]\n",
    ],
)
def test_a_file_that_is_not_a_parameter_list_is_bad_input(text: str) -> None:
    with pytest.raises(CheckInputError) as exc:
        scan_text(text, "p.yaml")
    message = str(exc.value)
    assert message.startswith("p.yaml")
    assert "\n" not in message
    assert isinstance(exc.value, FlightmixError)


def test_an_empty_file_is_an_empty_list() -> None:
    assert scan_text("", "p.yaml").params == scan_text("# nothing\n").params
    assert len(scan_text("[]\n").params) == 0


def test_scan_file_reports_unreadable_files(tmp_path: Path) -> None:
    with pytest.raises(CheckInputError, match="cannot read"):
        scan_file(tmp_path / "missing.yaml")
    binary = tmp_path / "binary.yaml"
    binary.write_bytes(b"\xff\xfe\x00junk")
    with pytest.raises(CheckInputError, match="not UTF-8"):
        scan_file(binary)


def test_the_whole_example_board_scans_clean() -> None:
    path = Path(__file__).resolve().parents[1] / "data" / "example-saved-params-vtail.yaml"
    result = scan_file(path)
    assert result.findings == ()
    assert len(result.params) == len(SCHEMA)
