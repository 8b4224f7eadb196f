"""The README tells the truth: its sample outputs are what its own commands print, and it links
nothing outside the repository but the public ROSflight pages.

A sample is a fenced block whose lines starting with ``$ flightmix`` are commands; the lines
after a command, up to the next one, are what it prints on standard output. A line ``...``
(indented or not) stands for any number of lines. The commands run in a scratch folder holding
a copy of ``examples/``, in order, so a later command may read what an earlier one wrote.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
PUBLIC_PAGES = ("https://docs.rosflight.org", "https://github.com/rosflight/")


def _samples() -> list[list[tuple[str, list[str]]]]:
    """Each sample block as (command, expected stdout lines) pairs."""
    blocks = re.findall(r"^```[a-z]*\n(.*?)^```$", README, flags=re.MULTILINE | re.DOTALL)
    samples = []
    for block in blocks:
        lines = block.splitlines()
        if not lines or not lines[0].startswith("$ flightmix "):
            continue
        runs: list[tuple[str, list[str]]] = []
        for line in lines:
            if line.startswith("$ "):
                runs.append((line[2:], []))
            else:
                runs[-1][1].append(line)
        samples.append(runs)
    return samples


def _matches(expected: list[str], actual: list[str]) -> bool:
    """Whether ``actual`` is ``expected`` with each ``...`` standing for zero or more lines."""
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head.strip() == "...":
        return any(_matches(rest, actual[i:]) for i in range(len(actual) + 1))
    return bool(actual) and actual[0].rstrip() == head.rstrip() and _matches(rest, actual[1:])


SAMPLES = _samples()


def test_the_readme_has_samples() -> None:
    assert len(SAMPLES) >= 3, "the README's sample blocks start with '$ flightmix'"


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda s: s[-1][0].split()[1])
def test_readme_sample_is_what_the_command_prints(
    sample: list[tuple[str, list[str]]], tmp_path: Path
) -> None:
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    for command, expected in sample:
        argv = shlex.split(command)
        assert argv[0] == "flightmix"
        res = subprocess.run(
            [sys.executable, "-m", "flightmix", *argv[1:]],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            check=False,
            timeout=300,
        )
        assert res.returncode in (0, 1), f"{command}: exit {res.returncode}: {res.stderr}"
        actual = res.stdout.splitlines()
        assert _matches(expected, actual), (
            f"README sample of `{command}` differs from what it prints:\n" + res.stdout
        )


def test_readme_links_stay_inside_the_repository() -> None:
    for url in re.findall(r"https?://[^\s)>\]`\"]+", README):
        assert url.startswith(PUBLIC_PAGES), f"README links outside the repository: {url}"
    for target in re.findall(r"\]\(([^)]+)\)", README):
        if target.startswith(("#", *PUBLIC_PAGES)):
            continue
        assert (ROOT / target.split("#")[0]).exists(), f"README links a missing file: {target}"


def test_readme_names_no_file_outside_the_repository() -> None:
    assert "../" not in README, "the README points at a file a user's clone does not have"
