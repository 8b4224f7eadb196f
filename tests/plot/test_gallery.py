"""The gallery: every canned mixer and every example airframe renders; docs/gallery is complete."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from flightmix.firmware._canned import CANNED_NAMES
from flightmix.plot._gallery import gallery_entries, make_gallery

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
DOCS = ROOT / "docs" / "gallery"
PNG = b"\x89PNG\r\n\x1a\n"


def test_entries_cover_every_canned_mixer_and_airframe() -> None:
    entries = gallery_entries(AIRFRAMES)
    slugs = [e.slug for e in entries]
    assert slugs[: len(CANNED_NAMES)] == list(CANNED_NAMES)
    files = sorted(AIRFRAMES.glob("*.yaml")) if AIRFRAMES.is_dir() else []
    assert [e.path for e in entries[len(CANNED_NAMES) :]] == files
    assert len(set(slugs)) == len(slugs)


def test_every_entry_renders(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    written = make_gallery(tmp_path, airframes=AIRFRAMES, directions=24)
    entries = gallery_entries(AIRFRAMES)
    assert [p.name for p in written] == [f"{e.slug}.png" for e in entries] + ["README.md"]
    readme = (tmp_path / "README.md").read_text(encoding="utf-8")
    for e in entries:
        png = (tmp_path / f"{e.slug}.png").read_bytes()
        assert png.startswith(PNG) and 5_000 < len(png) < 150_000, e.slug
        assert f"![{e.slug}]({e.slug}.png)" in readme
        assert f"## {e.heading}" in readme


def test_committed_gallery_is_complete() -> None:
    """docs/gallery holds a picture of every entry, and its page shows each (run
    ``python docs/make_gallery.py`` after adding an airframe or changing the drawing)."""
    readme = (DOCS / "README.md").read_text(encoding="utf-8")
    shown = set(re.findall(r"!\[[^\]]*\]\(([^)]+\.png)\)", readme))
    for e in gallery_entries(AIRFRAMES):
        assert (DOCS / f"{e.slug}.png").read_bytes().startswith(PNG), e.slug
        assert f"{e.slug}.png" in shown, e.slug
