"""Benchmark the streamed log-like inputs (issue 22, item 1): time and each child's own peak memory.

Run by hand (it prints figures; it asserts nothing)::

    .venv/bin/python benchmarks/bench_streaming.py [--cases-mb 20] [--scenario-mb 4.2]

Every figure is measured in a fresh child process, which prints its own high-water mark
(``VmHWM`` of ``/proc/self/status``) at its end, so the parent's memory is not counted:

- ``flightmix control --input CASES --output R --compare`` on the reference corpus's 70 cases
  (tests/data/controller_examples.jsonl, 321 kB) and on the same cases repeated with distinct
  names to ``--cases-mb`` (default 20 MB), and, for comparison, the same big file read whole
  and parsed into a list of cases as ``control`` did before it streamed; and one case of
  ``--steps`` bare steps (default 150,000: a 2.6 MB line), written a step at a time;
- ``load_scenario`` of a scenario of RC events every 5 ms to ``--scenario-mb`` (default 4.2 MB,
  just past the old 4 MB limit), and a file of 26 events; and composing an eighth of that file
  whole, as ``load_scenario`` did before.

Targets (2-core machine): the 20 MB case file replays with a peak within 16 MB of the 321 kB
corpus's (the test's bound; under 200 MB in all) and within 60 s; a scenario costs at most
1.5 kB per event beyond the small file's peak (the events are kept; the text and the YAML tree
are not).
"""

from __future__ import annotations

import argparse
import json
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "controller_examples.jsonl"

_PEAK = """
for line in open("/proc/self/status"):
    if line.startswith("VmHWM:"):
        print("PEAK_KB", line.split()[1], file=sys.stderr)
"""
CONTROL = "import sys\nfrom flightmix import cli\ncode = cli.main(sys.argv[1:])\n" + _PEAK
CONTROL_WHOLE = (
    "import sys\nfrom flightmix import cli\nfrom flightmix.firmware._corpus import read_cases\n"
    "text = open(sys.argv[1], encoding='utf-8').read()\n"
    "cases = list(read_cases(text.splitlines(), sys.argv[1]))\n" + _PEAK
)
SCENARIO = (
    "import sys\nfrom flightmix.sim._scenario_file import load_scenario\n"
    "n = len(load_scenario(sys.argv[1]).events)\n" + _PEAK
)
SCENARIO_WHOLE = (
    "import sys\nfrom flightmix.errors import ScenarioError\n"
    "from flightmix.sim._scenario_file import _Reader\nfrom flightmix.yamlnodes import compose\n"
    "reader = _Reader(sys.argv[1])\n"
    "root = compose(open(sys.argv[1], encoding='utf-8').read(), sys.argv[1], ScenarioError)\n"
    "events = [reader.event(n, 'e') for n in root.value[-1][1].value]\n" + _PEAK
)


def child(script: str, *args: str) -> tuple[float, float]:
    """(seconds, peak RSS in MB) of ``script`` run in a fresh Python with ``args``."""
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", script, *args], capture_output=True, text=True, check=False
    )
    seconds = time.perf_counter() - t0
    kb = [line.split()[1] for line in done.stderr.splitlines() if line.startswith("PEAK_KB")]
    if done.returncode != 0 or not kb:
        raise SystemExit(f"child failed ({done.returncode}): {done.stderr.strip()[-300:]}")
    return seconds, int(kb[0]) / 1024


def cases_file(path: pathlib.Path, min_bytes: int) -> int:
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
    return n


def scenario_file(path: pathlib.Path, min_bytes: int) -> int:
    head = "flightmix_scenario: 1\nname: long\nduration_s: 3600\nevents:\n  - {t_s: 0, arm: true}\n"
    n, size = 1, len(head)
    with path.open("w", encoding="utf-8") as f:
        f.write(head)
        while size < min_bytes:
            line = (
                f"  - {{t_s: {n * 0.005:.3f}, "
                f"rc: {{us: [1500, 1500, {1000 + n % 1000}, 1500, 1000, 1000, 1000, 1000]}}}}\n"
            )
            f.write(line)
            size += len(line)
            n += 1
    return n


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases-mb", type=float, default=20.0)
    parser.add_argument("--scenario-mb", type=float, default=4.2)
    parser.add_argument("--steps", type=int, default=150_000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        d = pathlib.Path(tmp)
        big = d / "cases.jsonl"
        n_cases = cases_file(big, int(args.cases_mb * 2**20))
        mb = big.stat().st_size / 2**20
        out = str(d / "r.jsonl")
        base = ["control", "--output", out, "--force", "--compare", "--input"]
        s0, m0 = child(CONTROL, *base, str(DATA))
        s1, m1 = child(CONTROL, *base, str(big))
        s2, m2 = child(CONTROL_WHOLE, str(big))
        print(f"control --compare, 70 cases (0.31 MB): {s0:6.1f} s, peak {m0:6.1f} MB")
        print(
            f"control --compare, {n_cases} cases ({mb:.1f} MB): {s1:6.1f} s, peak {m1:6.1f} MB "
            f"(+{m1 - m0:.1f} MB)"
        )
        print(f"  the same file read whole (no replay): {s2:6.1f} s, peak {m2:6.1f} MB "
              f"(+{m2 - m0:.1f} MB)")  # fmt: skip
        one = d / "one.jsonl"
        steps = [{"t_us": 1000 * (i + 1)} for i in range(args.steps)]
        one.write_text(json.dumps({"name": "long", "steps": steps}) + "\n", "utf-8")
        s3, m3 = child(CONTROL, "control", "--output", out, "--force", "--input", str(one))
        print(
            f"control, one case of {args.steps} steps ({one.stat().st_size / 2**20:.1f} MB): "
            f"{s3:6.1f} s, peak {m3:6.1f} MB (+{m3 - m0:.1f} MB)"
        )
        small = d / "short.yaml"
        n_small = scenario_file(small, 2000)
        long = d / "long.yaml"
        n_long = scenario_file(long, int(args.scenario_mb * 2**20))
        part = d / "part.yaml"
        n_part = scenario_file(part, int(args.scenario_mb * 2**20 / 8))
        t0, p0 = child(SCENARIO, str(small))
        t1, p1 = child(SCENARIO, str(long))
        t2, p2 = child(SCENARIO_WHOLE, str(part))
        t3, p3 = child(SCENARIO, str(part))
        per = (p1 - p0) * 2**20 / (n_long - n_small)
        print(f"load_scenario, {n_small} events: {t0:6.1f} s, peak {p0:6.1f} MB")
        print(
            f"load_scenario, {n_long} events ({long.stat().st_size / 2**20:.1f} MB): {t1:6.1f} s, "
            f"peak {p1:6.1f} MB ({per:.0f} bytes per event)"
        )
        per_stream = (p3 - p0) * 2**20 / (n_part - n_small)
        per_whole = (p2 - p0) * 2**20 / (n_part - n_small)
        print(
            f"  {n_part} events: streamed {t3:.1f} s, {per_stream:.0f} bytes per event; "
            f"composed whole {t2:.1f} s, {per_whole:.0f} bytes per event"
        )


if __name__ == "__main__":
    main()
