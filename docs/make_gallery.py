"""Regenerate docs/gallery/: every canned mixer and every example airframe, as PNG + README.md.

Usage (from anywhere; needs matplotlib, ``pip install -e '.[plot]'``)::

    python docs/make_gallery.py
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from flightmix.plot import make_gallery  # noqa: E402


def main() -> int:
    """Write docs/gallery/*.png and docs/gallery/README.md."""
    written = make_gallery(ROOT / "docs" / "gallery", airframes=ROOT / "examples" / "airframes")
    for path in written:
        print(path.relative_to(ROOT))
    return 0


if __name__ == "__main__":
    sys.exit(main())
