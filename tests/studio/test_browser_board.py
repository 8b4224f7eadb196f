"""The Board panel in a real browser: a studio started with ``--udp`` to the board emulator
(tests/board/board_emulator.py, a ROSflight board's MAVLink parameter protocol on loopback)."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from live_studio import LiveStudio, live_studio

pytest.importorskip("pymavlink")
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "board"))
from board_emulator import BoardEmulator

TIMEOUT_MS = 60_000


@pytest.fixture(scope="module")
def board() -> Iterator[BoardEmulator]:
    with BoardEmulator() as emulator:
        yield emulator


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory, board: BoardEmulator) -> Iterator[LiveStudio]:
    """A studio with the Board panel, talking to the emulator."""
    udp = f"127.0.0.1:{board.address[1]}"
    root, logs = tmp_path_factory.mktemp("studio-dir"), tmp_path_factory.mktemp("logs")
    with live_studio(root, logs, "--udp", udp) as running:
        yield running


def test_pull_diff_and_push_with_read_back(page: Any, board: BoardEmulator) -> None:
    from playwright.sync_api import expect

    panel = page.locator("#board-panel")
    expect(panel).to_be_visible(timeout=TIMEOUT_MS)
    expect(page.get_by_test_id("board-target")).to_contain_text("udp:127.0.0.1:")
    page.get_by_test_id("example-select").select_option("hex_x")
    columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
    expect(columns).to_have_count(6, timeout=TIMEOUT_MS)

    page.get_by_test_id("board-pull").click()
    result = page.get_by_test_id("board-result")
    expect(result).to_contain_text("PRIMARY_MIXER", timeout=TIMEOUT_MS)
    page.get_by_test_id("board-diff").click()
    expect(result).to_contain_text("PRIMARY_MIXER", timeout=TIMEOUT_MS)

    page.once("dialog", lambda dialog: dialog.accept())  # the push asks first
    page.get_by_test_id("board-push").click()
    expect(page.get_by_test_id("board-verdict")).to_contain_text(
        "every value read back", timeout=TIMEOUT_MS
    )
    assert board.get("PRIMARY_MIXER") == 11


def test_a_declined_push_sends_nothing(page: Any, board: BoardEmulator) -> None:
    from playwright.sync_api import expect

    page.get_by_test_id("canned-select").select_option("QUAD_X")
    expect(page.get_by_test_id("mixer-source")).to_contain_text("QUAD_X", timeout=TIMEOUT_MS)
    before = board.get("PRIMARY_MIXER")
    page.once("dialog", lambda dialog: dialog.dismiss())
    page.get_by_test_id("board-push").click()
    page.wait_for_timeout(500)
    assert board.get("PRIMARY_MIXER") == before
    assert page.get_by_test_id("board-verdict").count() == 0
