"""``python -m flightmix.board._dialect``: regenerate ``rosflight.py`` from ``rosflight.xml``."""

from flightmix.board._dialect import generate

print(f"wrote {generate()}")
