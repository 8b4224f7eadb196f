"""The studio's Board panel: pull, diff and push over the board link, one operation at a time.

With the same safety as ``flightmix board`` (:mod:`flightmix.board`): a push of a file that
``flightmix check`` finds errors in is refused, an armed board is refused, and every value set
is read back. The link is opened for each operation and closed after it.
"""

from __future__ import annotations

import threading
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

from flightmix.errors import BoardLinkError, BoardRefusedError, StudioRequestError, one_line
from flightmix.studio._api import PARAMS_SOURCE, text_field


@dataclass
class BoardSession:
    """The board the studio was started with (``--udp HOST:PORT`` or ``--device DEV``).

    Attributes
    ----------
    udp, device, baud
        Where the board is (one of ``udp``, ``device``).
    sysid
        The board's SYS_ID (``None``: learnt from its traffic).
    timeout_s
        How long to wait for the board to answer, seconds.
    """

    udp: str | None = None
    device: str | None = None
    baud: int = 921600
    sysid: int | None = None
    timeout_s: float = 3.0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @property
    def target(self) -> str:
        """``udp:HOST:PORT`` or ``serial:DEV``, as /api/examples shows it."""
        return f"udp:{self.udp}" if self.udp is not None else f"serial:{self.device}"

    def _open(self) -> Any:
        try:
            from flightmix.board import (
                BoardLink,
                LinkTimeouts,
                SerialTransport,
                UdpTransport,
                parse_udp_address,
            )
        except ModuleNotFoundError as exc:
            missing = (exc.name or "pymavlink").split(".")[0]
            raise BoardLinkError(
                f"the board link needs {missing}: pip install 'flightmix[board]'"
            ) from None
        if self.udp is not None:
            transport: Any = UdpTransport(*parse_udp_address(self.udp))
        else:
            try:
                transport = SerialTransport(str(self.device), self.baud)
            except ModuleNotFoundError:
                raise BoardLinkError(
                    "serial ports need pyserial: pip install 'flightmix[board]'"
                ) from None
        return BoardLink(transport, self.sysid, LinkTimeouts(answer=self.timeout_s))

    @contextmanager
    def _link(self) -> Iterator[Any]:
        """The board link, open for one operation, with this session to itself (a second
        operation meanwhile is refused, not queued)."""
        if not self._lock.acquire(blocking=False):
            raise BoardRefusedError(
                "the board is busy with another operation; try again when it ends"
            )
        try:
            link = self._open()
            try:
                yield link
            finally:
                link.close()
        finally:
            self._lock.release()

    def pull(self, body: Mapping[str, Any]) -> dict[str, Any]:
        """``POST /api/board/pull``: every parameter of the board as a parameter file's text."""
        from flightmix.params import dumps_params

        with self._link() as link:
            board = link.pull(None)
        params = board.to_paramset()
        return {
            "params": dumps_params(params),
            "port": link.transport.name,
            "sysid": link.sysid,
            "count": len(params),
        }

    def diff(self, body: Mapping[str, Any]) -> dict[str, Any]:
        """``POST /api/board/diff``: what pushing the page's file would change."""
        from flightmix.board import board_diff
        from flightmix.studio._api import params_of

        file = params_of(text_field(body, "params") or "")
        with self._link() as link:
            board = link.pull(None)
        data = board_diff(board, file).to_json()
        return {
            "diff": data["changes"],
            "same": data["same"],
            "result": data,
            "port": link.transport.name,
            "text": diff_text(data, f"pushing the file to {link.transport.name}"),
        }

    def push(self, body: Mapping[str, Any]) -> dict[str, Any]:
        """``POST /api/board/push {"params", "write": false, "dry_run": false, "force":
        false}``: ``flightmix board push``'s JSON (sets what differs, reads every value back)."""
        from flightmix.board import push_params
        from flightmix.check import check_text, scan_text

        text = text_field(body, "params") or ""
        flags = {}
        for name in ("write", "dry_run", "force"):
            value = body.get(name, False)
            if not isinstance(value, bool):
                raise StudioRequestError(f"{name}: expected true or false")
            flags[name] = value
        report = check_text(text, PARAMS_SOURCE)
        if report.errors and not flags["force"]:
            first = report.errors[0]
            n = len(report.errors)
            raise BoardRefusedError(
                f"{PARAMS_SOURCE}: flightmix check finds {n} error{'s' if n > 1 else ''} "
                f"(first: {first.rule}: {first.message}); fix the file or push with force"
            )
        scan = scan_text(text, PARAMS_SOURCE)
        skipped = tuple(sorted(scan.names - set(scan.params)))
        with self._link() as link:
            pushed = push_params(
                link, scan.params, skipped=skipped, write=flags["write"], dry_run=flags["dry_run"]
            )
        data = pushed.to_json()
        data["exit_code"] = pushed.exit_code
        data["problems"] = list(pushed.problems())
        data["notes"] = list(pushed.notes())
        return data

    def close(self) -> None:
        """Nothing stays open between operations."""


def diff_text(data: Mapping[str, Any], what: str) -> str:
    """A plain table of a diff's JSON form (``flightmix board diff``'s text, in short)."""
    changes = data.get("changes", [])
    if not changes:
        lines = [f"{what} changes nothing"]
    else:
        lines = [f"{what} changes {len(changes)} parameter{'s' if len(changes) != 1 else ''}:"]
        for c in changes:
            cause = c.get("cause") or "the file"
            lines.append(f"  {c.get('name')}  {c.get('before')} -> {c.get('after')}  {cause}")
    if data.get("not_on_board"):
        lines.append(
            "not on the board (a loader cannot set them): " + ", ".join(data["not_on_board"])
        )
    if data.get("unreachable"):
        lines.append("undone by the board's side effects: " + ", ".join(data["unreachable"]))
    return "\n".join(one_line(line) if i == 0 else line for i, line in enumerate(lines))
