"""Take the screenshots of docs/studio.md: run by hand after changing the page.

    python docs/studio/screenshots.py

It starts ``flightmix studio`` on an empty scratch folder (``--port 0 --no-browser``), drives
Debian's chromium headless with Playwright, and writes docs/studio/*.png: the page with hex_x
loaded, a reversed spin and its check error, and a flown hover with its plots.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from playwright.sync_api import expect, sync_playwright

HERE = Path(__file__).resolve().parent
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]


def start(folder: Path) -> tuple[subprocess.Popen[str], str]:
    """``flightmix studio folder`` and the URL it prints first."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "flightmix", "studio", str(folder), "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE,
        text=True,
    )
    assert proc.stdout is not None
    line = proc.stdout.readline()
    if not line.startswith("flightmix studio: "):
        proc.kill()
        sys.exit(f"the studio printed {line!r}")
    return proc, line.split(": ", 1)[1].strip()


def union_clip(page: Any, *selectors: str) -> dict[str, float]:
    """The rectangle (page coordinates) around the elements ``selectors`` name."""
    boxes = [page.locator(s).bounding_box() for s in selectors]
    x0 = min(b["x"] for b in boxes)
    y0 = min(b["y"] for b in boxes)
    x1 = max(b["x"] + b["width"] for b in boxes)
    y1 = max(b["y"] + b["height"] for b in boxes)
    return {"x": x0 - 6, "y": y0 - 6, "width": x1 - x0 + 12, "height": y1 - y0 + 12}


def main() -> int:
    with tempfile.TemporaryDirectory() as scratch:
        proc, url = start(Path(scratch))
        try:
            with sync_playwright() as pw:
                chromium = pw.chromium.launch(
                    executable_path=shutil.which("chromium"), args=CHROMIUM_ARGS
                )
                page = chromium.new_page(viewport={"width": 1400, "height": 900})
                page.goto(url)
                page.get_by_test_id("example-select").select_option("hex_x")
                columns = page.get_by_test_id("mixer-matrix").locator("th[scope=col]")
                expect(columns).to_have_count(6, timeout=60_000)
                expect(page.get_by_test_id("authority-view").locator("table")).to_have_count(
                    2, timeout=60_000
                )
                time.sleep(0.5)
                page.screenshot(path=HERE / "studio-hex_x.png")

                page.get_by_test_id("rotor-spin-0").select_option("CW")
                error = page.get_by_test_id("findings").locator("[data-severity=error]")
                expect(error.first).to_be_visible(timeout=60_000)
                time.sleep(0.5)
                clip = union_clip(page, "#airframe-panel", "#layout-panel", "#check-panel")
                page.screenshot(path=HERE / "studio-spin-reversed.png", clip=clip, full_page=True)

                page.get_by_test_id("rotor-spin-0").select_option("CCW")
                expect(error).to_have_count(0, timeout=60_000)
                page.get_by_test_id("fly-button").click()
                verdict = page.get_by_test_id("sim-verdict")
                expect(verdict).to_contain_text("flew", timeout=180_000)
                page.locator("#fly-panel").screenshot(path=HERE / "studio-hover.png")
                chromium.close()
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=30)
    for png in sorted(HERE.glob("*.png")):
        print(f"{png.relative_to(HERE.parent.parent)}: {png.stat().st_size // 1024} KB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
