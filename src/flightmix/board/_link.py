"""The parameter protocol with a ROSflight board (docs/firmware/board.md §7), over a transport.

:class:`BoardLink` learns the board's system id from its traffic, pulls every parameter
(re-requesting missing indices until complete), sets values and confirms each one by its echo
or by reading it back, and sends commands with a timeout on the acknowledgement. Every wait is
bounded; a board that does not answer raises :class:`~flightmix.errors.BoardLinkError` naming the
port and how long flightmix waited.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass

from flightmix.board._mavlink import (
    BOARD_COMPID,
    PARAM_VALUE,
    ROSFLIGHT_CMD_ACK,
    ROSFLIGHT_STATUS,
    STATUSTEXT,
    Codec,
    ParamValue,
    Received,
    encode_value,
)
from flightmix.board._transport import Transport
from flightmix.errors import BoardLinkError
from flightmix.firmware import verified_equal
from flightmix.params import ParamSet

Progress = Callable[[int, int], None]

#: Most bytes flightmix puts in one datagram or serial write (several MAVLink frames).
MAX_WRITE = 512


@dataclass(frozen=True)
class LinkTimeouts:
    """How long the link waits (seconds) and how often it retries.

    Attributes
    ----------
    answer
        For the first sign of the board (its system id), and for a pull to make progress.
    quiet
        Silence in the PARAM_VALUE stream after which missing values are re-requested.
    echo
        For the echoes or read-backs of a batch of sets.
    ack
        For one acknowledgement of a command (then it is resent).
    retries
        Rounds of re-requests or re-sends before giving up.
    heartbeat
        Period of flightmix's own HEARTBEAT (the SIL board sends to whoever sent last).
    settle
        Silence after the last answer to a burst of sets or reads that ends the wait for it.
    """

    answer: float = 3.0
    quiet: float = 0.1
    echo: float = 0.3
    ack: float = 1.0
    retries: int = 8
    heartbeat: float = 1.0
    settle: float = 0.025


@dataclass(frozen=True)
class BoardParams:
    """Every parameter a board reported, by index (name, type code, raw bytes)."""

    values: tuple[ParamValue, ...]

    def by_name(self) -> dict[str, ParamValue]:
        return {p.name: p for p in self.values}

    def decoded(self) -> dict[str, int | float]:
        """name -> value (int32 or float32 decoded from the raw bytes)."""
        return {p.name: p.value() for p in self.values}

    def to_paramset(self) -> ParamSet:
        """The parameters as a :class:`ParamSet` (with the board's own type codes)."""
        return ParamSet(
            {p.name: p.value() for p in self.values}, {p.name: p.type_code for p in self.values}
        )


@dataclass(frozen=True)
class SetOutcome:
    """What became of one set: confirmed, or the value the board holds instead (``None``:
    nothing came back at all)."""

    name: str
    wanted: int | float
    confirmed: bool
    board_value: int | float | None


class BoardLink:
    """A conversation with one board over ``transport``.

    Parameters
    ----------
    transport
        A :class:`~flightmix.board._transport.Transport`.
    sysid
        The board's system id (``SYS_ID``); learnt from its traffic when ``None``.
    timeouts
        :class:`LinkTimeouts`.
    """

    def __init__(
        self,
        transport: Transport,
        sysid: int | None = None,
        timeouts: LinkTimeouts | None = None,
    ) -> None:
        self.transport = transport
        self.sysid = sysid
        self.timeouts = timeouts or LinkTimeouts()
        self.codec = Codec()
        self.armed: bool | None = None
        self.status_texts: list[str] = []
        self._serial = 0
        self._params: list[tuple[int, ParamValue]] = []  # (serial, value), newest last
        self._acks: list[tuple[int, int, int]] = []  # (serial, command, success)
        self._last_heartbeat = -1e9
        self._accept_sysids: set[int] = set()
        self._status_time = -1e9
        #: System ids the board's own traffic came from (for messages about a wrong --sysid).
        self.seen_sysids: set[int] = set()

    # -- plumbing ---------------------------------------------------------------------------
    def _send(self, data: bytes) -> None:
        self._heartbeat()
        self.transport.send(data)

    def _send_all(self, frames: Sequence[bytes]) -> None:
        """Send ``frames`` back to back, several to a write (at most ``MAX_WRITE`` bytes)."""
        chunk = b""
        for f in frames:
            if chunk and len(chunk) + len(f) > MAX_WRITE:
                self._send(chunk)
                chunk = b""
            chunk += f
        if chunk:
            self._send(chunk)

    def _heartbeat(self, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self._last_heartbeat >= self.timeouts.heartbeat:
            self._last_heartbeat = now
            self.transport.send(self.codec.heartbeat())

    def _pump(self, timeout: float) -> list[Received]:
        """Read what arrives within ``timeout`` s (at least one read) and record it."""
        self._heartbeat()
        messages = self.codec.feed(self.transport.receive(timeout))
        for m in messages:
            self._serial += 1
            if m.msgid == PARAM_VALUE and m.compid == 0:
                if self.sysid is None or m.sysid == self.sysid or m.sysid in self._accept_sysids:
                    self._params.append((self._serial, m.fields["param"]))
            elif m.msgid == ROSFLIGHT_CMD_ACK:
                self._acks.append((self._serial, m.fields["command"], m.fields["success"]))
            elif m.msgid == ROSFLIGHT_STATUS and m.compid == BOARD_COMPID:
                if self.sysid is None or m.sysid == self.sysid:
                    self.armed = bool(m.fields["armed"])
                    self._status_time = time.monotonic()
            elif m.msgid == STATUSTEXT:
                self.status_texts.append(m.fields["text"])
            if m.compid == BOARD_COMPID and m.msgid not in (STATUSTEXT, ROSFLIGHT_CMD_ACK):
                self.seen_sysids.add(m.sysid)
                if self.sysid is None:
                    self.sysid = m.sysid
        return messages

    def _mark(self) -> int:
        return len(self._params)

    def _params_since(self, mark: int) -> Iterable[ParamValue]:
        return (p for _, p in self._params[mark:])

    def _fail(self, what: str, waited: float) -> BoardLinkError:
        return BoardLinkError(f"{self.transport.name}: {what} (waited {waited:.1f} s)")

    # -- connection -------------------------------------------------------------------------
    def connect(self) -> int:
        """Make the board talk to us and learn its system id; returns it."""
        self._heartbeat(force=True)
        start = time.monotonic()
        while self.sysid is None:
            waited = time.monotonic() - start
            if waited > self.timeouts.answer:
                raise self._fail("no board answered", waited)
            self._pump(0.05)
        return self.sysid

    def wait_status(self, max_age: float = 0.3) -> bool:
        """Whether the board is armed, from a ROSFLIGHT_STATUS (10 Hz) at most ``max_age`` s old."""
        start = time.monotonic()
        if start - self._status_time > max_age:
            self.armed = None
        while self.armed is None:
            waited = time.monotonic() - start
            if waited > self.timeouts.answer:
                raise self._fail("the board sent no ROSFLIGHT_STATUS", waited)
            self._pump(0.05)
        return self.armed

    # -- pull -------------------------------------------------------------------------------
    def pull(self, progress: Progress | None = None, method: str = "read") -> BoardParams:
        """Every parameter of the board, re-requesting missing indices until complete.

        ``method="read"`` (default) asks for every index with PARAM_REQUEST_READ, at most
        ``window`` requests outstanding (the board answers each at once, so this is not limited
        by its one-value-per-loop dump and stays below its 256-packet transmit queue);
        ``"list"`` sends PARAM_REQUEST_LIST and fills the gaps of the dump by index.
        """
        if method == "read":
            return self._pull_by_index(progress)
        target = self.connect()
        got: dict[int, ParamValue] = {}
        count: int | None = None
        mark = self._mark()
        self._send(self.codec.request_list(target))
        start = last_arrival = last_progress = time.monotonic()
        while count is None or len(got) < count:
            self._pump(0.01)
            new = list(self._params_since(mark))
            mark = self._mark()
            now = time.monotonic()
            dump_ended = False
            for p in new:
                count = p.count if count is None else count
                if p.index < count:
                    if p.index not in got:
                        last_progress = now
                    got[p.index] = p
                    dump_ended = dump_ended or p.index == count - 1
            if new:
                last_arrival = now
                if progress is not None and count:
                    progress(len(got), count)
            if count is not None and len(got) >= count:
                break
            if now - last_progress > self.timeouts.answer:
                if count is None:
                    others = sorted(self.seen_sysids - {target})
                    hint = f"; its traffic comes from system {others[0]}" if others else ""
                    raise self._fail(
                        f"the board (system {target}) sent no parameters{hint}", now - start
                    )
                raise self._fail(
                    f"{count - len(got)} of {count} parameters never arrived", now - start
                )
            if count is None:
                if now - last_arrival >= self.timeouts.quiet * 3:
                    self._send(self.codec.request_list(target))  # the request or the dump lost
                    last_arrival = now
                continue
            if dump_ended or now - last_arrival >= self.timeouts.quiet:
                self._send_all(
                    [self.codec.request_read(target, index=i) for i in range(count) if i not in got]
                )
                last_arrival = time.monotonic()
        assert count is not None
        return BoardParams(tuple(got[i] for i in range(count)))

    def _pull_by_index(self, progress: Progress | None, window: int = 64) -> BoardParams:
        target = self.connect()
        got: dict[int, ParamValue] = {}
        count: int | None = None
        outstanding: dict[int, tuple[int, float]] = {}  # index -> (request number, time)
        sent = 0
        mark = self._mark()
        start = last_progress = time.monotonic()
        listed = False
        while count is None or len(got) < count:
            now = time.monotonic()
            # A request is lost when its time is up, or when one sent well after it was answered
            # (the link keeps order).
            answered_up_to = 0
            for i, (_, t) in list(outstanding.items()):
                if now - t > self.timeouts.quiet:
                    del outstanding[i]
            limit = count if count is not None else window
            free = window - len(outstanding)
            frames = []
            if free > 0:
                for i in range(limit):
                    if free <= 0:
                        break
                    if i not in got and i not in outstanding:
                        sent += 1
                        outstanding[i] = (sent, now)
                        frames.append(self.codec.request_read(target, index=i))
                        free -= 1
            self._send_all(frames)
            self._pump(0.005)
            now = time.monotonic()
            new = list(self._params_since(mark))
            mark = self._mark()
            for p in new:
                count = p.count if count is None else count
                if p.index < count:
                    if p.index not in got:
                        last_progress = now
                    got[p.index] = p
                    entry = outstanding.pop(p.index, None)
                    if entry is not None:
                        answered_up_to = max(answered_up_to, entry[0])
            if answered_up_to:
                for i, (number, _) in list(outstanding.items()):
                    if number < answered_up_to - 8:
                        del outstanding[i]
            if new and progress is not None and count:
                progress(len(got), count)
            if count is None and not listed and now - start > self.timeouts.quiet * 3:
                listed = True  # nothing answered a read: try the list request as well
                self._send(self.codec.request_list(target))
            if now - last_progress > self.timeouts.answer:
                if count is None:
                    others = sorted(self.seen_sysids - {target})
                    hint = f"; its traffic comes from system {others[0]}" if others else ""
                    raise self._fail(
                        f"the board (system {target}) sent no parameters{hint}", now - start
                    )
                raise self._fail(
                    f"{count - len(got)} of {count} parameters never arrived", now - start
                )
        return BoardParams(tuple(got[i] for i in range(count)))

    # -- reads and sets -----------------------------------------------------------------------
    def read(self, names: Sequence[str]) -> dict[str, ParamValue]:
        """Read ``names`` by name (PARAM_REQUEST_READ, index -1); silent names are left out."""
        target = self.connect()
        mark = self._mark()
        self._send_all([self.codec.request_read(target, name=name) for name in names])
        return self._collect(mark, set(names), self.timeouts.echo)

    def _collect(self, mark: int, names: set[str], timeout: float) -> dict[str, ParamValue]:
        """PARAM_VALUEs of ``names`` arriving after ``mark``: until all came, ``timeout`` passed,
        or, once some came, the stream was quiet for ``timeouts.settle`` (the board answers a
        burst synchronously, so the rest are lost or will not come)."""
        out: dict[str, ParamValue] = {}
        now = time.monotonic()
        deadline = now + timeout
        last = None
        while names - out.keys() and now < deadline:
            self._pump(min(0.005, max(deadline - now, 0)))
            now = time.monotonic()
            for p in self._params_since(mark):
                if p.name in names:
                    out[p.name] = p
                last = now
            mark = self._mark()
            if last is not None and now - last >= self.timeouts.settle:
                break
        return out

    def set_many(
        self,
        values: Sequence[tuple[str, int | float, int]],
        batch: int = 60,
        progress: Progress | None = None,
    ) -> list[SetOutcome]:
        """Set every ``(name, value, type_code)`` and confirm each by echo or read-back.

        Sent in batches of ``batch`` back to back, in order; a value with no matching echo is
        read back by name; one that still differs is sent again, up to ``timeouts.retries``
        rounds. The order among ``values`` must not matter (the caller groups dependent sets).
        """
        target = self.connect()
        wanted = {n: (v, t) for n, v, t in values}
        order = [n for n, _, _ in values]
        last_seen: dict[str, int | float] = {}
        confirmed: set[str] = set()
        pending = list(order)
        done = 0
        for _ in range(self.timeouts.retries + 1):
            if not pending:
                break
            unconfirmed: list[str] = []
            for i in range(0, len(pending), batch):
                chunk = pending[i : i + batch]
                mark = self._mark()
                frames = []
                for name in chunk:
                    value, code = wanted[name]
                    frames.append(
                        self.codec.param_set(target, name, encode_value(value, code), code)
                    )
                self._send_all(frames)
                echoes = self._collect(mark, set(chunk), self.timeouts.echo)
                for name in chunk:
                    if name in echoes:
                        last_seen[name] = echoes[name].value()
                        if verified_equal(last_seen[name], wanted[name][0]):
                            confirmed.add(name)
                            done += 1
                            continue
                    unconfirmed.append(name)
                if progress is not None:
                    progress(done, len(order))
            if not unconfirmed:
                break
            # No echo (already equal, or lost) or another value: read them back.
            mark = self._mark()
            self._send_all([self.codec.request_read(target, name=name) for name in unconfirmed])
            reads = self._collect(mark, set(unconfirmed), self.timeouts.echo)
            pending = []
            for name in unconfirmed:
                if name in reads:
                    last_seen[name] = reads[name].value()
                    if verified_equal(last_seen[name], wanted[name][0]):
                        confirmed.add(name)
                        done += 1
                        continue
                pending.append(name)
        return [SetOutcome(n, wanted[n][0], n in confirmed, last_seen.get(n)) for n in order]

    def set_sysid(self, new: int) -> SetOutcome:
        """Set ``SYS_ID`` to ``new``: the echo comes from the new id, which is used from then on."""
        old = self.connect()
        self._accept_sysids.add(new)
        outcome = self.set_many([("SYS_ID", new, 6)])[0]
        if not outcome.confirmed:
            # The set may have worked with its echo lost: ask the new id.
            self.sysid = new
            got = self.read(["SYS_ID"])
            if "SYS_ID" in got and got["SYS_ID"].value() == new:
                return SetOutcome("SYS_ID", new, True, new)
            self.sysid = old
            return outcome
        self.sysid = new
        return outcome

    # -- commands ---------------------------------------------------------------------------
    def command(self, code: int, tries: int = 3) -> bool | None:
        """Send ROSFLIGHT_CMD ``code`` until acknowledged; the ack's success, or ``None`` if no
        ack came in ``tries`` x ``timeouts.ack`` seconds."""
        self.connect()
        for _ in range(tries):
            serial_mark = self._serial
            self._send(self.codec.command(code))
            deadline = time.monotonic() + self.timeouts.ack
            while time.monotonic() < deadline:
                self._pump(0.01)
                for serial, cmd, success in self._acks:
                    if serial > serial_mark and cmd == code:
                        return bool(success)
        return None

    def close(self) -> None:
        self.transport.close()
