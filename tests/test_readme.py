"""The README and the pages of ``docs/`` tell the truth: their sample outputs are what their own
commands print, and they link nothing outside the repository but the public ROSflight pages.

A sample is a fenced block whose lines starting with ``$ flightmix`` are commands; the lines
after a command, up to the next one, are what it prints on standard output. A line ``...``
(indented or not) stands for any number of lines. The commands run in a scratch folder holding
a copy of ``examples/``, in order, so a later command may read what an earlier one wrote. A block
whose first line is not a ``$ flightmix`` command is only shown, never run (a board the test
cannot reach, a file the reader has to bring).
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
#: The README and every page under docs/, as paths relative to the repository.
PAGES = [Path("README.md"), *sorted(p.relative_to(ROOT) for p in (ROOT / "docs").rglob("*.md"))]
PUBLIC_PAGES = ("https://docs.rosflight.org", "https://github.com/rosflight/")
#: Pages linked before they exist: written on another branch of the same issue (remove an entry
#: once the page is in the tree).
WRITTEN_ELSEWHERE: set[Path] = set()


def _text(page: Path) -> str:
    return (ROOT / page).read_text(encoding="utf-8")


def _samples(text: str) -> list[list[tuple[str, list[str]]]]:
    """Each sample block of ``text`` as (command, expected stdout lines) pairs."""
    blocks = re.findall(r"^```[a-z]*\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL)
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


SAMPLES = [
    pytest.param(page, sample, id=f"{page}:{sample[-1][0].split()[1]}")
    for page in PAGES
    for sample in _samples(_text(page))
]


def test_the_readme_walks_through_a_new_vehicle() -> None:
    commands = [command.split()[1] for sample in _samples(README) for command, _ in sample]
    for step in ("design", "check", "plot", "sim", "authority"):
        assert step in commands, f"the README's walkthrough runs no `flightmix {step}`"
    assert "flightmix board push" in README


@pytest.mark.parametrize("page", [p for p in PAGES if p.parent == Path("docs")], ids=str)
def test_every_topic_page_has_a_sample(page: Path) -> None:
    reference = {"airframe-format.md", "firmware-canned.md", "gains.md", "physics.md"}
    if page.name in reference or page.name == "scenarios.md":
        pytest.skip("a reference page of a topic (its commands are on the topic's page)")
    if page.name == "architecture.md":
        pytest.skip("the maintainers' page: tests/test_layers.py checks it against the code")
    assert _samples(_text(page)), f"{page}: no sample block starting with '$ flightmix'"


@pytest.mark.parametrize(("page", "sample"), SAMPLES)
def test_sample_is_what_the_command_prints(
    page: Path, sample: list[tuple[str, list[str]]], tmp_path: Path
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
        assert res.returncode in (0, 1), f"{page}: {command}: exit {res.returncode}: {res.stderr}"
        actual = res.stdout.splitlines()
        assert _matches(expected, actual), (
            f"{page}: sample of `{command}` differs from what it prints:\n" + res.stdout
        )


@pytest.mark.parametrize("page", PAGES, ids=str)
def test_links_stay_inside_the_repository(page: Path) -> None:
    text = _text(page)
    if page == Path("README.md"):  # the pages of docs/ may cite other projects' public pages
        for url in re.findall(r"https?://[^\s)>\]`\"]+", text):
            assert url.startswith(PUBLIC_PAGES), f"{page} links outside the repository: {url}"
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if target.startswith(("#", *PUBLIC_PAGES)):
            continue
        path = (ROOT / page.parent / target.split("#")[0]).resolve()
        assert path.is_relative_to(ROOT), f"{page} links outside the repository: {target}"
        if path.relative_to(ROOT) in WRITTEN_ELSEWHERE:
            continue
        assert path.exists(), f"{page} links a missing file: {target}"


def test_readme_names_no_file_outside_the_repository() -> None:
    assert "../" not in README, "the README points at a file a user's clone does not have"


def test_readme_stays_short() -> None:
    assert len(README.splitlines()) <= 210, "the README is the door: topics go to docs/"
