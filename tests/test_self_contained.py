"""Nothing in the repository points at a file a user's clone does not have: the reference notes
the firmware facts were first gathered in, or the folder beside the repository that held them.
The facts themselves are in docs/firmware/, which the code cites instead.
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# Spelt in pieces, so that this file does not name them itself.
OUTSIDE = (
    "../" + "shared",
    "/work/" + "shared",
    "firmware-" + "behaviour.md",
    "board-" + "link.md",
    "firmware-" + "controller.md",
    "rosflight-" + "sim-model.md",
)


def _tracked_files() -> list[Path]:
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    res = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True, text=True
    )
    return [ROOT / name for name in res.stdout.split("\0") if name]


def test_no_tracked_file_names_a_file_outside_the_repository() -> None:
    offenders = []
    for path in _tracked_files():
        if not path.is_file():
            continue
        text = path.read_bytes().decode("utf-8", errors="replace")
        name = path.relative_to(ROOT)
        for number, line in enumerate(text.splitlines(), start=1):
            offenders += [f"{name}:{number}: {word}" for word in OUTSIDE if word in line]
    assert offenders == [], "point these at docs/firmware/ instead:\n" + "\n".join(offenders)


def test_the_firmware_pages_the_code_cites_exist() -> None:
    for page in ("mixer.md", "controller.md", "board.md", "simulator.md"):
        assert (ROOT / "docs" / "firmware" / page).is_file(), page
