"""``flightmix control``: replay controller cases (reference corpus format) through the
firmware-equivalent RC / command manager / controller path.

::

    flightmix control --input cases.jsonl --output results.jsonl [--force] [--compare]

Each input line is a case ``{"name", "params", "rho"?, "steps", "expected"?}``
(docs/firmware/controller.md §13); each output line is ``{"name": ..., "outputs": [one record
per step with every output key of §13]}``. With ``--compare``, cases that carry ``expected``
records are compared (floats within 1e-5 relative or 1e-6 absolute) and the first difference of
each failing case is printed. Exit codes: 0 ok; 1 ``--compare`` found a difference; 2 bad input
(one line naming the file, line number and key).

The case file streams (:class:`~flightmix.textio.LineStream`): there is no limit on its size,
and memory does not grow with it. One case is read at a time, and its steps are replayed,
written and compared one at a time, so the memory used beyond the interpreter is that of the
largest single case's input (a line of at most 16 MB; parsed, about 22 times its length: 350 MB
for a 16 MB line of 889,000 bare steps; a 2.6 MB line of 150,000 steps replays with a peak
37 MB above the corpus's, against 1 GB when a case's records were all held) plus the listed
mismatches (at most :data:`MAX_LISTED` lines of text). A 20 MB case file (4,620 cases) replays
with ``--compare`` in 9-10 s with a peak resident set of 145 MB, 3 MB above the 321 kB corpus's
(``benchmarks/bench_streaming.py``, 2-core machine). A malformed line is
found when it is reached: the run stops with exit 2 naming ``file:line: key`` and writes no
output (the output is written atomically).
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK, one_line

EXIT_MISMATCH = EXIT_FOUND_ERROR
#: The most mismatching cases printed one by one by ``--compare`` (the count covers them all).
MAX_LISTED = 1000


def add_parser(subparsers: Any) -> None:
    """Add the ``control`` subcommand to ``subparsers`` (an argparse subparsers action)."""
    p = subparsers.add_parser(
        "control",
        help="replay controller cases (RC, offboard, state) through the firmware controller",
        description=(
            "Replay controller cases written in the reference corpus format (one JSON object per "
            "line: name, params, optional rho, steps) through the firmware-equivalent RC / "
            "command manager / controller path, and write one line per case with the output "
            "record of every step."
        ),
    )
    p.add_argument("--input", required=True, metavar="CASES.jsonl", help="cases, one per line")
    p.add_argument("--output", required=True, metavar="RESULTS.jsonl", help="results to write")
    p.add_argument("--force", action="store_true", help="overwrite RESULTS if it exists")
    p.add_argument(
        "--compare",
        action="store_true",
        help="compare with the cases' 'expected' records; exit 1 on a difference",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    """Run ``flightmix control`` with parsed ``args``; returns the exit code."""
    import json

    from flightmix.atomic import atomic_output
    from flightmix.errors import ControllerInputError, OutputExistsError
    from flightmix.firmware import differences, iter_case, read_cases, record_text, result_head
    from flightmix.textio import LineStream

    with LineStream(args.input, ControllerInputError, what="one case per line") as lines:
        source = lines.source
        if not args.force and os.path.lexists(args.output):
            raise OutputExistsError(f"{args.output}: exists; use --force to overwrite")
        mismatched: list[str] = []
        n_mismatched = 0
        n_cases = 0
        compared = 0
        steps = 0
        with atomic_output(args.output, force=args.force) as f:
            for case in read_cases((text for _, text in lines), source):
                n_cases += 1
                check = args.compare and case.expected is not None
                first: tuple[str, Any, Any, float] | None = None
                n_diffs = 0
                f.write(result_head(case.name))
                try:
                    for i, record in enumerate(iter_case(case)):
                        text = record_text(record)
                        f.write(text if i == 0 else "," + text)
                        steps += 1
                        if check:
                            assert case.expected is not None
                            diffs = differences(case.expected[i], json.loads(text), f"[{i}]")
                            if diffs and first is None:
                                first = diffs[0]
                            n_diffs += len(diffs)
                except ControllerInputError as exc:
                    raise ControllerInputError(f"{source}:{case.line}: {exc}") from None
                f.write("]}\n")
                if check:
                    compared += 1
                if first is not None:
                    n_mismatched += 1
                    if len(mismatched) < MAX_LISTED:
                        path, want, got, _ = first
                        mismatched.append(
                            f"{source}:{case.line}: {case.name}: outputs{_index(path)}: "
                            f"expected {want!r}, got {got!r} ({n_diffs} differences)"
                        )
            if n_cases == 0:
                raise ControllerInputError(f"{source}: the file is empty")
    print(
        f"replayed {n_cases} cases ({steps} steps) -> {one_line(str(args.output))}",
        file=sys.stderr,
    )
    if args.compare:
        for line in mismatched:
            print(line)
        if n_mismatched > len(mismatched):
            print(f"... and {n_mismatched - len(mismatched)} more cases that differ (not listed)")
        print(
            f"{compared - n_mismatched} of {compared} cases with expected outputs match"
            + ("" if compared == n_cases else f" ({n_cases - compared} without expected)")
        )
        return EXIT_MISMATCH if n_mismatched else EXIT_OK
    return EXIT_OK


def _index(path: str) -> str:
    return path if path.startswith("[") else f".{path}"
