"""One grammar for parameter files: the strict reader and check's lenient scanner read entries
the same way (flightmix.params._grammar), and one "did you mean" helper serves every message."""

from __future__ import annotations

from pathlib import Path

import pytest

from flightmix.check._scan import scan_text
from flightmix.errors import ParamFileError
from flightmix.params import loads_params
from flightmix.params._grammar import compose_entries, read_entries

SRC = Path(__file__).resolve().parents[2] / "src" / "flightmix"

VALUES = [
    "4.0", "1e3", "4.5", "1e400", "99999999999", "3.5e38", "nan", ".inf", "0x10", "1_000", "+5",
    "-0", "'5'", "5.", ".5", "1" + "0" * 5000, "-2147483648", "2147483648", "1e-50", "yes", "~",
    "[1]", '"3"', "1e+20", "{a: 1}",
]  # fmt: skip


@pytest.mark.parametrize("name", ["PRIMARY_MIXER", "MOTOR_IDLE_THR"])
@pytest.mark.parametrize("value", VALUES, ids=lambda v: v[:12])
def test_strict_and_lenient_accept_the_same_values(name: str, value: str) -> None:
    code = 6 if name == "PRIMARY_MIXER" else 9
    text = f"- {{name: {name}, type: {code}, value: {value}}}\n"
    scanned = scan_text(text, "p.yaml")
    try:
        strict = loads_params(text, "p.yaml")
    except ParamFileError as exc:
        assert str(exc).startswith(f"p.yaml:1: {name}: expected ")
        assert name not in scanned.params
        assert [f.rule for f in scanned.findings] == ["param-bad-value"]
        return
    assert scanned.params[name] == strict[name]
    assert scanned.findings == ()


def test_entries_are_located_with_their_problem() -> None:
    text = (
        "- {name: PRIMARY_MIXER, type: 6, value: 2}\n"
        "- {name: MIXR, type: 6, value: 2}\n"
        "- {name: RC_F_AXIS, type: 9, value: 2}\n"
        "- [1, 2]\n"
        "- {name: FAILSAFE_THR, type: 9, value: nan, extra: 1}\n"
    )
    root = compose_entries(text, "p.yaml", ParamFileError)
    assert root is not None
    entries = read_entries(root)
    assert [(e.line, e.name, e.code, e.value) for e in entries] == [
        (1, "PRIMARY_MIXER", 6, 2),
        (2, "MIXR", 6, 2),  # not a board name: the policy is the reader's
        (3, "RC_F_AXIS", 9, None),
        (4, None, None, None),
        (5, "FAILSAFE_THR", 9, None),
    ]
    assert [e.problem and e.problem.kind for e in entries] == [
        None, None, "type-board", "entry", "entry",
    ]  # fmt: skip
    assert entries[4].extra[0].text == "extra"


def test_the_grammar_and_did_you_mean_are_written_once() -> None:
    for path in SRC.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        rel = path.relative_to(SRC).as_posix()
        if rel != "params/_grammar.py":
            assert 'r"[-+]?[0-9]+"' not in text, rel
            assert "nan|inf|infinity" not in text, rel
        if rel != "textio.py":
            assert "difflib" not in text, rel
