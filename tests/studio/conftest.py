"""Fixtures of the studio's tests.

Browser tests (tests/studio/test_browser*.py): one live studio per test module, started as the
user starts it (``python -m flightmix studio DIR --port 0 --no-browser``, the URL read from its
first line of standard output, stopped with SIGTERM), and one headless Debian chromium driven by
Playwright's sync API. Without chromium or Playwright the browser tests are skipped with the
reason, except when ``FLIGHTMIX_REQUIRE_BROWSER=1`` (``.ci/run`` sets it): there a missing
browser is a failure.
"""

from __future__ import annotations

import os
import shutil
from collections.abc import Iterator
from typing import Any, NoReturn

import pytest
from live_studio import LiveStudio, live_studio

#: Whether a missing browser fails the browser tests instead of skipping them.
REQUIRE_BROWSER = os.environ.get("FLIGHTMIX_REQUIRE_BROWSER") == "1"
#: chromium's flags for a headless run on a machine without a display, GPU or network.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
]


#: Why the browser tests were skipped (printed at the end of the run), if they were.
SKIPPED_BECAUSE: set[str] = set()


def missing_browser(reason: str) -> NoReturn:
    """Skip the test for ``reason``, or fail it when the browser is required."""
    if REQUIRE_BROWSER:
        pytest.fail(f"{reason} (FLIGHTMIX_REQUIRE_BROWSER=1: the browser tests must run)")
    SKIPPED_BECAUSE.add(reason)
    pytest.skip(reason)


def pytest_terminal_summary(terminalreporter: Any) -> None:
    """Say why the browser tests were skipped, even without ``-rs``."""
    for reason in sorted(SKIPPED_BECAUSE):
        terminalreporter.write_line(f"flightmix studio: browser tests skipped: {reason}")


@pytest.fixture(scope="module")
def studio(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LiveStudio]:
    """A studio serving an empty folder, for the whole test module."""
    with live_studio(tmp_path_factory.mktemp("studio-dir"), tmp_path_factory.mktemp("logs")) as s:
        yield s


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """A headless chromium for the whole test module (Playwright's ``Browser``)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing_browser("Playwright is not installed (pip install -e '.[test]')")
    executable = shutil.which("chromium")
    if executable is None:
        missing_browser("chromium is not installed (apt-get install chromium; .ci/run does it)")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        try:
            yield chromium
        finally:
            chromium.close()


@pytest.fixture
def console_errors() -> list[str]:
    """The errors the test's page logs (console errors and uncaught exceptions). chromium logs
    every HTTP error answer too ("Failed to load resource: ... 400"): a test that provokes one
    on purpose removes exactly that entry."""
    return []


@pytest.fixture
def page(browser: Any, studio: LiveStudio, console_errors: list[str]) -> Iterator[Any]:
    """A fresh page on the studio (its own context); after the test, no console errors."""
    context = browser.new_context(viewport={"width": 1400, "height": 1000})
    page = context.new_page()
    errors = console_errors

    def note(message: Any) -> None:
        if message.type == "error":
            errors.append(f"console error: {message.text} ({message.location.get('url')})")

    page.on("console", note)
    page.on("pageerror", lambda error: errors.append(f"page error: {error}"))
    page.goto(studio.url)
    yield page
    context.close()
    assert not errors, "the page logged errors:\n" + "\n".join(errors)
