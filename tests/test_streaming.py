"""Log-like inputs stream (issue 22, item 1): no size limit, memory that does not grow with them.

A controller case file of more than 20 MB (the reference corpus's 70 cases, repeated with
distinct names) replays through ``flightmix control --input ... --compare`` in a child process
whose own peak resident set (``VmHWM`` read at its end) exceeds that of the 321 kB corpus by
less than :data:`GROWTH_BOUND_MB`; the same child reading the file whole, as ``control`` did
before, exceeds it (so the bound tells the two apart). Files read whole by design (parameter
and airframe files) keep their 4 MB limit, and the refusal says which files have it and why.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

from flightmix import cli
from flightmix.errors import ControllerInputError
from flightmix.textio import MAX_FILE_BYTES, LineStream, TextStream

DATA = pathlib.Path(__file__).parent / "data" / "controller_examples.jsonl"

#: The most a child's peak resident set may grow (MB) from the 321 kB corpus to a 20 MB file
#: of the same cases: less than the file itself (reading it whole costs about 40 MB).
GROWTH_BOUND_MB = 16
#: The peak resident set (MB) of a child replaying the 20 MB file, numba and numpy included
#: (measured 149 MB on the 2-core reference machine).
ABSOLUTE_BOUND_MB = 300

#: Runs the CLI in-process and prints the process's own high-water mark on stderr (kB).
_WRAPPER = """
import sys
from flightmix import cli
code = cli.main(sys.argv[1:])
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
sys.exit(code)
"""

#: Reads a case file whole, the way ``control`` did before it streamed (the control experiment).
_WHOLE = """
import sys
from flightmix import cli
from flightmix.firmware._corpus import read_cases, run_case
text = open(sys.argv[1], encoding="utf-8").read()
cases = list(read_cases(text.splitlines(), sys.argv[1]))
for case in cases[:1]:
    run_case(case)
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
"""


def repeated_cases(path: pathlib.Path, min_bytes: int) -> tuple[int, int]:
    """Write the corpus's cases again and again (names made distinct, ``name#k``) into ``path``
    until it holds at least ``min_bytes``; returns (cases, bytes)."""
    lines = DATA.read_text("utf-8").splitlines()
    n = size = k = 0
    with path.open("w", encoding="utf-8") as f:
        while size < min_bytes:
            for line in lines:
                case = json.loads(line)
                case["name"] = f"{case['name']}#{k}"
                text = json.dumps(case, separators=(",", ":")) + "\n"
                f.write(text)
                size += len(text.encode("utf-8"))
                n += 1
            k += 1
    return n, size


def peak_mb(script: str, *args: str) -> tuple[float, subprocess.CompletedProcess[str]]:
    """Run ``script`` in a fresh Python with ``args``; its own peak RSS (MB) and the result."""
    done = subprocess.run(
        [sys.executable, "-c", script, *args],
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"},
        check=False,
    )
    kb = [line.split()[1] for line in done.stderr.splitlines() if line.startswith("PEAK_KB")]
    assert kb, done.stderr
    return int(kb[0]) / 1024, done


# -- control --input: a 20 MB case file -------------------------------------------------------
def test_a_20_mb_case_file_replays_with_bounded_memory(tmp_path: pathlib.Path) -> None:
    big = tmp_path / "cases.jsonl"
    n_cases, size = repeated_cases(big, 20 * 1024 * 1024 + 1)
    assert size > 20 * 1024 * 1024 and size > 4 * MAX_FILE_BYTES
    out_small = tmp_path / "small.jsonl"
    small_mb, small = peak_mb(
        _WRAPPER, "control", "--input", str(DATA), "--output", str(out_small), "--compare"
    )
    assert small.returncode == 0, small.stderr
    out = tmp_path / "results.jsonl"
    big_mb, done = peak_mb(
        _WRAPPER, "control", "--input", str(big), "--output", str(out), "--compare"
    )
    assert done.returncode == 0, done.stderr
    assert f"{n_cases} of {n_cases} cases with expected outputs match" in done.stdout
    assert f"replayed {n_cases} cases" in done.stderr
    # Every case was replayed and written, in order, with its own name.
    names = [json.loads(line)["name"] for line in out.read_text("utf-8").splitlines()]
    assert len(names) == n_cases and names[-1].endswith(f"#{n_cases // 70 - 1}")
    assert big_mb < ABSOLUTE_BOUND_MB
    assert big_mb - small_mb < GROWTH_BOUND_MB, (small_mb, big_mb)
    # The control experiment: the same file read whole grows past the bound.
    whole_mb, whole = peak_mb(_WHOLE, str(big))
    assert whole.returncode == 0, whole.stderr
    assert whole_mb - small_mb > GROWTH_BOUND_MB, (small_mb, whole_mb)


#: The most a child's peak may grow per step of one long case (bytes): the steps are kept (a
#: case is one JSON line), their records are not (holding them all costs about 7.5 kB a step).
PER_STEP_BOUND_BYTES = 1536

#: Replays one case holding all its records, the way control did before it streamed them.
_HOLD_RECORDS = """
import sys
from flightmix import cli
from flightmix.firmware._corpus import read_cases, result_line, run_case
for case in read_cases(open(sys.argv[1], encoding="utf-8"), sys.argv[1]):
    line = result_line(case.name, run_case(case))
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
"""


def test_one_long_case_is_written_a_step_at_a_time(tmp_path: pathlib.Path) -> None:
    n_steps = 20_000
    one = tmp_path / "one.jsonl"
    steps = [{"t_us": 1000 * (i + 1)} for i in range(n_steps)]
    one.write_text(json.dumps({"name": "long", "steps": steps}) + "\n", "utf-8")
    small_mb, done = peak_mb(
        _WRAPPER, "control", "--input", str(DATA), "--output", str(tmp_path / "s")
    )
    assert done.returncode == 0, done.stderr
    out = tmp_path / "r.jsonl"
    long_mb, done = peak_mb(_WRAPPER, "control", "--input", str(one), "--output", str(out))
    assert done.returncode == 0, done.stderr
    (result,) = out.read_text("utf-8").splitlines()
    written = json.loads(result)
    assert written["name"] == "long" and len(written["outputs"]) == n_steps
    # The same bytes as the whole-case writer of the library.
    from flightmix.firmware._corpus import read_cases, result_line, run_case

    (case,) = read_cases([one.read_text("utf-8")])
    assert result == result_line(case.name, run_case(case))
    bound_mb = n_steps * PER_STEP_BOUND_BYTES / 2**20
    assert long_mb - small_mb < bound_mb, (small_mb, long_mb, bound_mb)
    held_mb, done = peak_mb(_HOLD_RECORDS, str(one))  # the control experiment
    assert done.returncode == 0, done.stderr
    assert held_mb - small_mb > bound_mb, (small_mb, held_mb, bound_mb)


def test_a_malformed_line_deep_in_a_large_file_is_named_and_nothing_is_written(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "cases.jsonl"
    n_cases, size = repeated_cases(big, MAX_FILE_BYTES + 1)
    assert size > MAX_FILE_BYTES  # refused whole before issue 22
    with big.open("a", encoding="utf-8") as f:
        f.write("\n" + json.dumps({"name": "late", "steps": [{"t_us": 1, "armed": 1}]}) + "\n")
    out = tmp_path / "out.jsonl"
    assert cli.main(["control", "--input", str(big), "--output", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("flightmix: error: ")
    assert f"cases.jsonl:{n_cases + 2}: steps[0].armed: expected true or false" in err
    assert not out.exists()


def test_compare_on_a_file_of_mismatches_lists_a_bounded_number(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from flightmix.cli import _control as control

    monkeypatch.setattr(control, "MAX_LISTED", 3)
    first = json.loads(DATA.read_text("utf-8").splitlines()[0])
    first["expected"][1]["u"][3] = 0.5
    bad = tmp_path / "bad.jsonl"
    bad.write_text((json.dumps(first) + "\n") * 5, "utf-8")
    out = tmp_path / "out.jsonl"
    assert cli.main(["control", "--input", str(bad), "--output", str(out), "--compare"]) == 1
    text = capsys.readouterr().out
    assert text.count("outputs[1].u[3]: expected 0.5") == 3
    assert "... and 2 more cases that differ (not listed)" in text
    assert "0 of 5 cases with expected outputs match" in text


def test_an_empty_or_unreadable_case_file_is_refused_in_one_line(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out.jsonl"
    empty = tmp_path / "empty.jsonl"
    empty.write_text("\n \n", "utf-8")
    assert cli.main(["control", "--input", str(empty), "--output", str(out)]) == 2
    assert capsys.readouterr().err.endswith("empty.jsonl: the file is empty\n")
    fifo = tmp_path / "fifo.jsonl"
    os.mkfifo(fifo)
    assert cli.main(["control", "--input", str(fifo), "--output", str(out)]) == 2
    assert "cannot read: not a regular file (a FIFO)" in capsys.readouterr().err
    assert cli.main(["control", "--input", "/dev/zero", "--output", str(out)]) == 2
    assert "cannot read: not a regular file (a device)" in capsys.readouterr().err
    binary = tmp_path / "bin.jsonl"
    binary.write_bytes(DATA.read_bytes().split(b"\n")[0] + b'\n{"name": "\xff"}\n')
    assert cli.main(["control", "--input", str(binary), "--output", str(out)]) == 2
    assert "bin.jsonl:2: cannot read: not UTF-8 text (byte 10 of the line)" in (
        capsys.readouterr().err
    )
    assert not out.exists()


# -- scenario files: events as long as the flight ------------------------------------------
#: The most a child's peak resident set may grow per event of a scenario (bytes): the events are
#: kept (the simulation needs them; about 0.8 kB each), the text and the YAML tree are not
#: (composing the whole file, as before issue 22, costs about 7 kB per event).
PER_EVENT_BOUND_BYTES = 1536

_LOAD_SCENARIO = """
import sys
from flightmix.sim._scenario_file import load_scenario
scenario = load_scenario(sys.argv[1])
print(len(scenario.events), scenario.events[-1].t_s, scenario.events[-1].data["us"][2])
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
"""

#: Composes the whole file first, the way load_scenario did before it streamed.
_COMPOSE_WHOLE = """
import sys
from flightmix.errors import ScenarioError
from flightmix.sim._scenario_file import _Reader
from flightmix.yamlnodes import compose
reader = _Reader(sys.argv[1])
root = compose(open(sys.argv[1], encoding="utf-8").read(), sys.argv[1], ScenarioError)
events = [reader.event(n, "e") for n in root.value[-1][1].value]
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
"""


def long_scenario(path: pathlib.Path, min_bytes: int, bad_at: int | None = None) -> int:
    """A scenario whose events set the RC throttle every 5 ms (and arm first) until the file
    holds ``min_bytes``; event number ``bad_at`` has a pulse of 9999 us. Returns the events."""
    head = "flightmix_scenario: 1\nname: long\nduration_s: 3600\nevents:\n  - {t_s: 0, arm: true}\n"
    n, size = 1, len(head)
    with path.open("w", encoding="utf-8") as f:
        f.write(head)
        while size < min_bytes:
            throttle = 9999 if n == bad_at else 1000 + n % 1000
            line = (
                f"  - {{t_s: {n * 0.005:.3f}, "
                f"rc: {{us: [1500, 1500, {throttle}, 1500, 1000, 1000, 1000, 1000]}}}}\n"
            )
            f.write(line)
            size += len(line)
            n += 1
    return n


def test_a_scenario_past_the_old_4_mb_limit_streams_its_events(tmp_path: pathlib.Path) -> None:
    big = tmp_path / "long.yaml"
    n_events = long_scenario(big, MAX_FILE_BYTES + 64 * 1024)
    small = tmp_path / "short.yaml"
    n_small = long_scenario(small, 2000)
    small_mb, done = peak_mb(_LOAD_SCENARIO, str(small))
    assert done.returncode == 0, done.stderr
    big_mb, done = peak_mb(_LOAD_SCENARIO, str(big))
    assert done.returncode == 0, done.stderr
    last = n_events - 1
    count, t_s, throttle = done.stdout.split()
    expected = (n_events, float(f"{last * 0.005:.3f}"), 1000 + last % 1000)
    assert (int(count), float(t_s), int(throttle)) == expected
    bound_mb = (n_events - n_small) * PER_EVENT_BOUND_BYTES / 2**20
    assert big_mb - small_mb < bound_mb, (small_mb, big_mb, bound_mb)
    # The control experiment, on an eighth of the file: composing it whole exceeds the bound.
    part = tmp_path / "part.yaml"
    n_part = long_scenario(part, MAX_FILE_BYTES // 8)
    whole_mb, done = peak_mb(_COMPOSE_WHOLE, str(part))
    assert done.returncode == 0, done.stderr
    assert whole_mb - small_mb > (n_part - n_small) * PER_EVENT_BOUND_BYTES / 2**20


def test_a_bad_event_in_a_long_scenario_is_named_by_line_and_field(tmp_path: pathlib.Path) -> None:
    from flightmix.errors import ScenarioError
    from flightmix.sim._scenario_file import load_scenario

    path = tmp_path / "long.yaml"
    long_scenario(path, 400_000, bad_at=3000)  # over 64 kB: libyaml's parser, where installed
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == (f"{path}:3005: events[3000].rc.us[2]: expected 0..3000 us, got 9999")


def test_a_scenario_that_is_not_text_or_not_a_file_is_refused_in_one_line(
    tmp_path: pathlib.Path,
) -> None:
    from flightmix.errors import ScenarioError
    from flightmix.sim._scenario_file import load_scenario

    path = tmp_path / "s.yaml"
    path.write_bytes(b"name: caf\xc3\xa9\nevents:\n  - {t_s: 0, arm: true, label: \xff}\n")
    with pytest.raises(ScenarioError, match=r"s.yaml: cannot read: not UTF-8 text \(byte 51\)$"):
        load_scenario(path)
    path.write_text("\n  \n", "utf-8")
    with pytest.raises(ScenarioError, match=r"s.yaml: the file is empty$"):
        load_scenario(path)
    path.write_text("# only a comment\n", "utf-8")
    with pytest.raises(ScenarioError, match=r"s.yaml: empty file: expected a scenario$"):
        load_scenario(path)
    with pytest.raises(ScenarioError, match=r"cannot read: not a regular file \(a device\)"):
        load_scenario("/dev/zero")
    path.write_text("events: [{t_s: 0, arm: true}]\nevents: []\n", "utf-8")
    with pytest.raises(ScenarioError, match=r"s.yaml:2: events: given twice"):
        load_scenario(path)
    path.write_text("events: &e [{t_s: 0, arm: true}, {t_s: 1, disarm: true}]\n", "utf-8")
    assert [e.kind for e in load_scenario(path).events] == ["arm", "disarm"]  # not streamed


# -- LineStream -------------------------------------------------------------------------------
def test_line_stream_numbers_every_line_across_blocks(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "l.txt"
    path.write_bytes(b"\xef\xbb\xbfone\r\n\ntwo" + "\u2028".encode() + b"x\nthree")
    with LineStream(path, ControllerInputError, block_bytes=3) as lines:
        got = list(lines)
        assert lines.bytes_read == path.stat().st_size
    assert got == [(1, "one"), (2, ""), (3, "two\u2028x"), (4, "three")]


def test_line_stream_refuses_a_line_longer_than_its_bound(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "l.txt"
    path.write_bytes(b"short\n" + b"x" * 100 + b"\nshort\n")
    with (
        LineStream(path, ControllerInputError, max_line_bytes=64, block_bytes=16) as lines,
        pytest.raises(ControllerInputError, match=r"l.txt:2: a line longer than 64 bytes \(one"),
    ):
        list(lines)
    with LineStream(path, ControllerInputError, max_line_bytes=100, block_bytes=16) as lines:
        assert [n for n, _ in lines] == [1, 2, 3]
    path.write_bytes(b"x" * 100)  # no line break at all: refused once past the bound
    with (
        LineStream(path, ControllerInputError, max_line_bytes=64, block_bytes=16) as lines,
        pytest.raises(ControllerInputError, match=r"l.txt:1: a line longer than 64 bytes"),
    ):
        list(lines)


def test_text_stream_decodes_characters_split_across_reads(tmp_path: pathlib.Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_bytes("\u00e9t\u00e9".encode())
    with TextStream(path, ControllerInputError) as f:
        got = [f.read(1) for _ in range(5)]
    assert "".join(got) == "\u00e9t\u00e9" and got[-1] == ""


# -- files read whole keep their limit, and say so --------------------------------------------
def test_the_4_mb_refusal_names_the_files_read_whole_and_that_logs_stream(
    tmp_path: pathlib.Path, capsys: pytest.CaptureFixture[str]
) -> None:
    big = tmp_path / "params.yaml"
    big.write_bytes(b"# padding\n" * (MAX_FILE_BYTES // 10 + 1))
    code = cli.main(["check", str(big)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.rstrip().endswith(
        f"params.yaml: cannot read: larger than 4 MB ({big.stat().st_size} bytes); parameter "
        "and airframe files are read whole and limited to 4 MB; logs stream without a limit"
    )
