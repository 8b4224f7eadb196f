"""Shared fixtures of the design tests: where the example airframes and the firmware data are."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
DATA = Path(__file__).parent / "data"
CANNED_FILE = ROOT / "tests" / "data" / "firmware_canned_mixers.json"


@pytest.fixture(scope="session")
def airframes_dir() -> Path:
    return AIRFRAMES


@pytest.fixture(scope="session")
def design_data() -> Path:
    return DATA


@pytest.fixture(scope="session")
def firmware_canned() -> dict[int, dict[str, Any]]:
    """The firmware's canned tables and applied matrices, by id (never typed into tests)."""
    d = json.loads(CANNED_FILE.read_text(encoding="utf-8"))
    return {int(k): v for k, v in d.items() if not k.startswith("_")}
