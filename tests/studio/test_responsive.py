"""A slow computation does not block the studio: while a Monte-Carlo flies, the live server
still answers the page's edits (the airframe, the check) at once, not after the flights."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")

from live_studio import LiveStudio, live_studio, page_token, request

from flightmix.studio import _api

#: Enough flights that the run outlasts the edits by far (20 took 1.7 s here, the two edits 0.7 s).
FLIGHTS = 80


def _post(studio: LiveStudio, token: str, path: str, body: dict[str, Any]) -> tuple[int, Any]:
    headers = {"X-Flightmix-Token": token, "Origin": studio.origin}
    return request(studio, "POST", path, body, headers, timeout_s=600.0)


def test_edits_are_answered_while_a_monte_carlo_flies(tmp_path: Path) -> None:
    root = tmp_path / "dir"
    root.mkdir()
    with live_studio(root, tmp_path) as studio:
        token = page_token(studio)
        quad, hex_x = _api.example_texts()["quad_x"], _api.example_texts()["hex_x"]
        status, design = _post(studio, token, "/api/design", {"airframe": quad})
        assert status == 200
        params = design["params"]
        # one flight first: numba's compile (a cold cache) is not what this test times
        status, _ = _post(
            studio, token, "/api/sim", {"params": params, "airframe": quad, "duration_s": 1}
        )
        assert status == 200
        flown: dict[str, Any] = {}

        def monte_carlo() -> None:
            flown["answer"] = _post(
                studio,
                token,
                "/api/sim",
                {"params": params, "airframe": quad, "monte_carlo": FLIGHTS},
            )
            flown["done_s"] = time.monotonic()

        flying = threading.Thread(target=monte_carlo, daemon=True)
        flying.start()
        time.sleep(0.5)  # the run has begun
        asked = time.monotonic()
        status, layout = _post(studio, token, "/api/airframe", {"airframe": hex_x})
        assert status == 200 and len(layout["layout"]["rotors"]) == 6
        status, checked = _post(studio, token, "/api/check", {"params": params, "airframe": quad})
        assert status == 200 and checked["counts"]["error"] == 0
        answered = time.monotonic()
        flying.join(timeout=600)
        assert not flying.is_alive()
        status, mc = flown["answer"]
        assert status == 200 and mc["n"] == FLIGHTS
        # both edits came back while the flights were still going, not after them
        assert answered < flown["done_s"], (
            f"the edits took {answered - asked:.1f} s and were answered after the Monte-Carlo "
            f"ended ({flown['done_s'] - asked:.1f} s after they were sent)"
        )
