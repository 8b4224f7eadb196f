"""Every case of the firmware's controller corpus, reproduced through the API and the CLI.

``tests/data/controller_examples.jsonl`` was printed by the firmware's own RC, command-manager and
controller sources (see tests/data/SOURCES.md); every output key of every step must match within
1e-5 relative or 1e-6 absolute (NaN matches NaN).
"""

from __future__ import annotations

import json
import pathlib
from typing import Any

import pytest

from flightmix import cli
from flightmix.firmware._corpus import OUTPUT_KEYS, differences, jsonable, read_cases, run_case

DATA = pathlib.Path(__file__).parents[1] / "data" / "controller_examples.jsonl"
CASES = list(read_cases(DATA.read_text("utf-8").splitlines(), str(DATA)))


def _roundtrip(outputs: list[dict[str, Any]]) -> Any:
    return json.loads(json.dumps(jsonable(outputs)))


def test_corpus_is_all_there() -> None:
    assert len(CASES) == 70
    assert sum(len(c.steps) for c in CASES) == 403
    assert all(c.expected is not None and len(c.expected) == len(c.steps) for c in CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_case_through_the_api(case: Any) -> None:
    outputs = _roundtrip(run_case(case))
    assert len(outputs) == len(case.expected)
    for i, (want, got) in enumerate(zip(case.expected, outputs, strict=True)):
        assert set(got) == set(OUTPUT_KEYS) == set(want), i
        diffs = differences(want, got)
        assert not diffs, f"step {i}: {diffs[:3]}"


def test_every_case_through_flightmix_control(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "results.jsonl"
    assert cli.main(["control", "--input", str(DATA), "--output", str(out)]) == 0
    lines = out.read_text("utf-8").splitlines()
    assert len(lines) == len(CASES)
    worst = 0.0
    for case, line in zip(CASES, lines, strict=True):
        result = json.loads(line)
        assert set(result) == {"name", "outputs"}
        assert result["name"] == case.name
        diffs = differences(list(case.expected), result["outputs"])
        assert not diffs, f"{case.name}: {diffs[:3]}"
        exact = differences(list(case.expected), result["outputs"], rel=0.0, abs_=0.0)
        worst = max([worst, *(d[3] / max(abs(float(d[1])), 1e-30) for d in exact)])
    # The corpus prints 9 significant digits; flightmix's float32 values agree to that precision.
    assert worst < 1e-8
    assert "replayed 70 cases (403 steps)" in capsys.readouterr().err


def test_compare_option_reports_match_and_mismatch(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.jsonl"
    assert cli.main(["control", "--input", str(DATA), "--output", str(out), "--compare"]) == 0
    assert "70 of 70 cases with expected outputs match" in capsys.readouterr().out
    # Change one expected number: --compare must find it and exit 1.
    first = json.loads(DATA.read_text("utf-8").splitlines()[0])
    first["expected"][1]["u"][3] = 0.5
    bad = tmp_path / "bad.jsonl"
    bad.write_text(json.dumps(first) + "\n", "utf-8")
    code = cli.main(["control", "--input", str(bad), "--output", str(out), "--compare", "--force"])
    text = capsys.readouterr().out
    assert code == 1
    assert "bad.jsonl:1: rate_roll_p_only: outputs[1].u[3]: expected 0.5" in text
    assert "0 of 1 cases with expected outputs match" in text
