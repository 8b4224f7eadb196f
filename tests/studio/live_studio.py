"""A live ``flightmix studio`` for the tests: started as the user starts it, stopped with SIGTERM.

``python -m flightmix studio DIR --port 0 --no-browser`` prints ``flightmix studio: URL`` as its
first line of standard output; the URL has the port the server picked.
"""

from __future__ import annotations

import http.client
import json
import re
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

#: How long the studio may take to print its URL (s): imports on a cold, busy machine.
START_TIMEOUT_S = 90.0


@dataclass(frozen=True)
class LiveStudio:
    """A running ``flightmix studio``: its URL, address and folder."""

    url: str  # http://127.0.0.1:PORT/
    host: str
    port: int
    root: Path  # the folder it opens and saves files in

    @property
    def origin(self) -> str:
        """The page's own origin, ``http://127.0.0.1:PORT``."""
        return self.url.rstrip("/")


@contextmanager
def live_studio(root: Path, logs: Path, *extra_args: str) -> Iterator[LiveStudio]:
    """Run ``flightmix studio root [extra_args]`` while the block runs (its output goes to
    ``logs``); on leaving, SIGTERM it and require exit status 0."""
    out_path, err_path = logs / "stdout.txt", logs / "stderr.txt"
    argv = [sys.executable, "-m", "flightmix", "studio", str(root), "--port", "0", "--no-browser"]
    with out_path.open("w") as out, err_path.open("w") as err:
        proc = subprocess.Popen(
            [*argv, *extra_args],
            stdout=out,
            stderr=err,
            stdin=subprocess.DEVNULL,
        )
    try:
        url = _first_line(proc, out_path, err_path)
        prefix = "flightmix studio: "
        assert url.startswith(prefix + "http://"), f"the studio's first line: {url!r}"
        url = url[len(prefix) :]
        hostport = url.removeprefix("http://").rstrip("/")
        host, port = hostport.rsplit(":", 1)
        yield LiveStudio(url=url, host=host, port=int(port), root=root)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, (
        f"the studio ended with {proc.returncode} on SIGTERM:\n{err_path.read_text()[-3000:]}"
    )


def _first_line(proc: subprocess.Popen[bytes], out_path: Path, err_path: Path) -> str:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        text = out_path.read_text(encoding="utf-8", errors="replace")
        if "\n" in text:
            return text.splitlines()[0]
        if proc.poll() is not None:
            break
        time.sleep(0.1)
    pytest.fail(
        f"flightmix studio printed no URL (exit {proc.poll()}):\n{err_path.read_text()[-3000:]}"
    )


def request(
    studio: LiveStudio,
    method: str,
    path: str,
    body: dict[str, Any] | None = None,
    headers: dict[str, str] | None = None,
    timeout_s: float = 60.0,
) -> tuple[int, dict[str, Any] | str]:
    """``method path`` on the live studio (its own Host; a JSON ``body``): status, JSON answer
    (or the text, if not JSON)."""
    conn = http.client.HTTPConnection(studio.host, studio.port, timeout=timeout_s)
    try:
        sent = {"Host": f"{studio.host}:{studio.port}", **(headers or {})}
        data = None
        if body is not None:
            data = json.dumps(body).encode()
            sent.setdefault("Content-Type", "application/json")
        conn.request(method, path, body=data, headers=sent)
        res = conn.getresponse()
        text = res.read().decode("utf-8", errors="replace")
        try:
            return res.status, json.loads(text)
        except json.JSONDecodeError:
            return res.status, text
    finally:
        conn.close()


def page_token(studio: LiveStudio) -> str:
    """The per-run token the page carries."""
    status, html = request(studio, "GET", "/")
    assert status == 200
    match = re.search(r'<meta name="flightmix-token" content="([^"]+)"', str(html))
    assert match and match.group(1) != "__FLIGHTMIX_TOKEN__"
    return match.group(1)
