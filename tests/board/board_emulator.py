"""A ROSflight board on loopback UDP, behaving as the firmware's MAVLink parameter protocol does.

Written from the contract, independently of ``flightmix.board``: its own MAVLink 1 framing and
CRC (from the contract's CRC_EXTRA table), its own side effects of PARAM_SET. Only the parameter
list (names, types, defaults) and the canned mixer tables come from flightmix, as data.

One main loop at ``loop_hz``: send (telemetry due, one PARAM_VALUE of a running dump, one
buffered STATUSTEXT), then receive and handle every complete message. Loss is simulated per
datagram in each direction with a seeded generator.

A reboot (ROSFLIGHT_CMD 8, or :meth:`BoardEmulator.reboot`) reloads the stored parameters and
re-initialises the mixer silently, as the firmware's ``Mixer::init_mixing`` does at boot: a canned
primary rewrites the header and the matrix (inverted for the multirotor tables, copied for the
fixed-wing ones), a canned secondary is inverted into ``SEC_MIXER_*``, an invalid secondary
becomes a copy of the primary. ``arithmetic="firmware"`` applies the matrices the real firmware
holds after ``init_mixing`` (x86-64 build, ``tests/data/firmware_canned_mixers.json``) instead of
flightmix's; ``arithmetic="h7"`` stands for a board whose inversion rounds
differently (the STM32H7 build's fused multiply-adds): every entry the board *computes* is off
flightmix's by two float32 ulps (about 2.4e-7 relative).
"""

from __future__ import annotations

import contextlib
import functools
import json
import random
import socket
import struct
import threading
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from flightmix.firmware._canned import canned_mixer
from flightmix.params._schema import SCHEMA

CRC_EXTRA = {
    0: 50,
    20: 214,
    21: 159,
    22: 220,
    23: 168,
    111: 34,
    188: 249,
    189: 113,
    191: 12,
    192: 134,
    253: 83,
    181: 67,
    180: 90,
    193: 1,
    195: 65,
}
LENGTH = {0: 9, 20: 20, 21: 2, 23: 23, 111: 16, 188: 1, 180: 43, 193: 70, 195: 16}
VERSION = b"latest-0-ge8cf6a0f"
REINIT = {"PRIMARY_MIXER", "SECONDARY_MIXER", "USE_MOTOR_PARAM", "RC_F_AXIS"}


def crc16(data: bytes, extra: int) -> int:
    """CRC-16/MCRF4XX over ``data`` then the CRC_EXTRA byte."""
    crc = 0xFFFF
    for byte in (*data, extra):
        tmp = byte ^ (crc & 0xFF)
        tmp = (tmp ^ (tmp << 4)) & 0xFF
        crc = ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF
    return crc


def frame(seq: int, sysid: int, compid: int, msgid: int, payload: bytes) -> bytes:
    body = bytes([len(payload), seq, sysid, compid, msgid]) + payload
    crc = crc16(body, CRC_EXTRA[msgid])
    return b"\xfe" + body + struct.pack("<H", crc)


def _f32_bytes(x: float) -> bytes:
    return struct.pack("<f", x)


@functools.cache
def _firmware_matrices() -> dict[str, Any]:
    path = Path(__file__).resolve().parents[1] / "data" / "firmware_canned_mixers.json"
    return json.loads(path.read_text())  # type: ignore[no-any-return]


def _firmware_matrix(mixer_id: int, which: str) -> np.ndarray:
    """The matrix the firmware holds for canned mixer ``mixer_id`` after ``init_mixing``."""
    return np.array(_firmware_matrices()[str(mixer_id)][which], dtype=np.float32)


class BoardEmulator:
    """The board. ``start()`` runs it in a thread; ``stop()`` ends it. Use as a context manager.

    Parameters
    ----------
    sysid
        ``SYS_ID`` at boot.
    loop_hz
        Main-loop rate (the dump sends one PARAM_VALUE per iteration).
    loss_out, loss_in
        Probability that a datagram from / to the board is lost.
    imu_hz
        Rate of SMALL_IMU telemetry (traffic a client has to skip).
    drop_acks
        Command codes whose ROSFLIGHT_CMD_ACK is never sent (the command is still done).
    default_client
        Where to send before any datagram was received (``None``: nowhere).
    arithmetic
        ``"x86"``: the board inverts its canned tables exactly as flightmix computes them;
        ``"h7"``: a few ulps off; ``"firmware"``: the real firmware's matrices (see the module
        docstring).
    """

    def __init__(
        self,
        *,
        sysid: int = 1,
        loop_hz: float = 1000.0,
        loss_out: float = 0.0,
        loss_in: float = 0.0,
        seed: int = 1,
        imu_hz: float = 100.0,
        drop_acks: Iterable[int] = (),
        default_client: tuple[str, int] | None = None,
        arithmetic: str = "x86",
    ) -> None:
        self.names = list(SCHEMA)  # index order
        self.kinds = [SCHEMA[n].kind for n in self.names]
        self.index = {n: i for i, n in enumerate(self.names)}
        self.ram = [self._encode(i, SCHEMA[n].default) for i, n in enumerate(self.names)]
        self.ram[self.index["SYS_ID"]] = struct.pack("<i", sysid)
        self.stored = list(self.ram)
        self.loop_hz = loop_hz
        self.loss_out = loss_out
        self.loss_in = loss_in
        self.rng = random.Random(seed)
        self.imu_hz = imu_hz
        self.drop_acks = set(drop_acks)
        if arithmetic not in ("x86", "h7", "firmware"):
            raise ValueError(f"arithmetic {arithmetic!r}: expected 'x86', 'h7' or 'firmware'")
        self.arithmetic = arithmetic
        self.boots = 0
        self.armed = False
        self.client = default_client
        self.connected = False
        self.dump_cursor: int | None = None
        self.seq = 0
        self.buffered_text: list[bytes] = []
        self.rx = bytearray()
        self.lock = threading.Lock()
        self.log: list[tuple[str, Any]] = []  # (event, detail) for tests
        self.sent_param_values = 0
        self.dump_started = 0.0
        self.dump_time = 0.0  # seconds of the last complete dump
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.address = self.sock.getsockname()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._boot()

    # -- values ---------------------------------------------------------------------------
    def _encode(self, i: int, value: int | float) -> bytes:
        return struct.pack("<i", int(value)) if self.kinds[i] == "int" else _f32_bytes(value)

    def _decode(self, i: int, raw: bytes) -> int | float:
        return struct.unpack("<i" if self.kinds[i] == "int" else "<f", raw)[0]  # type: ignore[no-any-return]

    def get(self, name: str) -> int | float:
        with self.lock:
            i = self.index[name]
            return self._decode(i, self.ram[i])

    def stored_value(self, name: str) -> int | float:
        with self.lock:
            i = self.index[name]
            return self._decode(i, self.stored[i])

    def put(self, name: str, value: int | float) -> None:
        """Change RAM directly (as a test's setup; no messages)."""
        with self.lock:
            i = self.index[name]
            self.ram[i] = self._encode(i, value)

    @property
    def sysid(self) -> int:
        return int(struct.unpack("<i", self.ram[self.index["SYS_ID"]])[0])

    # -- loop -----------------------------------------------------------------------------
    def start(self) -> BoardEmulator:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        self.sock.close()

    def __enter__(self) -> BoardEmulator:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    def _run(self) -> None:
        period = 1.0 / self.loop_hz
        t0 = time.monotonic()
        next_tick = t0
        last_hb = last_status = last_imu = -1e9
        while not self._stop.is_set():
            now = time.monotonic()
            with self.lock:
                if now - last_hb >= 1.0:
                    last_hb = now
                    self._send(0, struct.pack("<IBBBBB", 0, 2, 0, 0, 0, 2))
                if now - last_status >= 0.1:
                    last_status = now
                    self._send_status()
                if self.imu_hz and now - last_imu >= 1.0 / self.imu_hz:
                    last_imu = now
                    self._send(181, bytes(36))
                if self.dump_cursor is not None:
                    self._send_param(self.dump_cursor)
                    self.dump_cursor += 1
                    if self.dump_cursor >= len(self.names):
                        self.dump_cursor = None
                        self.dump_time = time.monotonic() - self.dump_started
                if self.connected and self.buffered_text:
                    garbage = int(time.monotonic() * 1e6) & 0xFF
                    self._send(253, self.buffered_text.pop(0), sysid=garbage)
                self._receive()
            next_tick += period
            delay = next_tick - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            else:
                next_tick = time.monotonic()

    def _send(
        self, msgid: int, payload: bytes, sysid: int | None = None, compid: int = 250
    ) -> None:
        data = frame(self.seq, self.sysid if sysid is None else sysid, compid, msgid, payload)
        self.seq = (self.seq + 1) % 256
        if self.client is None or self.rng.random() < self.loss_out:
            return
        with contextlib.suppress(OSError):
            self.sock.sendto(data, self.client)

    def _send_status(self) -> None:
        error = 0 if self.armed else 0xA1
        self._send(191, struct.pack("<HhhBBBBB", 0, 0, 2, int(self.armed), 0, 0, error, 2))

    def _send_param(self, i: int) -> None:
        self.sent_param_values += 1
        name = self.names[i].encode().ljust(16, b"\0")
        code = 6 if self.kinds[i] == "int" else 9
        payload = self.ram[i] + struct.pack("<HH", len(self.names), i) + name + bytes([code])
        self._send(22, payload, compid=0)

    def _text(self, severity: int, text: str) -> None:
        payload = bytes([severity]) + text.encode()[:50].ljust(50, b"\0")
        if self.connected:
            self._send(253, payload)
        else:
            self.buffered_text = [*self.buffered_text, payload][-25:]

    # -- receive --------------------------------------------------------------------------
    def _receive(self) -> None:
        while True:
            try:
                data, address = self.sock.recvfrom(65536)
            except (BlockingIOError, OSError):
                break
            if self.rng.random() < self.loss_in:
                continue
            self.client = address
            self.rx += data
        while True:
            start = self.rx.find(b"\xfe")
            if start < 0:
                self.rx.clear()
                return
            del self.rx[:start]
            if len(self.rx) < 8 or len(self.rx) < self.rx[1] + 8:
                return
            n = self.rx[1]
            body = bytes(self.rx[1 : 6 + n])
            msgid = self.rx[5]
            crc = struct.unpack("<H", self.rx[6 + n : 8 + n])[0]
            if msgid in CRC_EXTRA and crc16(body, CRC_EXTRA[msgid]) == crc:
                del self.rx[: 8 + n]
                payload = body[5:]
                want = LENGTH.get(msgid, len(payload))
                payload = payload[:want].ljust(want, b"\0")  # truncated / zero-filled
                self._handle(msgid, self.rx_sysid(body), payload)
            else:
                del self.rx[:1]  # not a frame (bad CRC, MAVLink 2, unknown): resync

    @staticmethod
    def rx_sysid(body: bytes) -> int:
        return body[2]

    def _find(self, field: bytes) -> int | None:
        for i, name in enumerate(self.names):
            raw = name.encode()
            if field[: len(raw)] == raw and (len(raw) == 16 or field[len(raw)] == 0):
                return i
        return None

    def _handle(self, msgid: int, sender: int, payload: bytes) -> None:
        self.log.append(("rx", msgid))
        if msgid == 0:
            self.connected = True
        elif msgid == 21:
            if payload[0] == self.sysid:
                self.dump_cursor = 0
                self.dump_started = time.monotonic()
        elif msgid == 20:
            index, target = struct.unpack("<hB", payload[:3])
            if target != self.sysid:
                return
            if index >= 0:
                if index < len(self.names):
                    self._send_param(index)
                return
            i = self._find(payload[4:20])
            if i is not None:
                self._send_param(i)
        elif msgid == 23:
            self._param_set(payload)
        elif msgid == 188:
            self._command(payload[0], sender)
        elif msgid == 111:
            tc1, ts1 = struct.unpack("<qq", payload)
            if tc1 == 0:
                self._send(111, struct.pack("<qq", time.monotonic_ns(), ts1))

    def _param_set(self, payload: bytes) -> None:
        raw, target, _comp, field, code = (
            payload[:4],
            payload[4],
            payload[5],
            payload[6:22],
            payload[22],
        )
        if code not in (6, 9) or target != self.sysid:
            return
        i = self._find(field)
        if i is None or (self.kinds[i] == "int") != (code == 6):
            return
        if not self._changes(i, raw):
            return
        self.ram[i] = raw
        name = self.names[i]
        if name.startswith("PRI_MIXER_") and name[10].isdigit() and not self._secondary_valid():
            self._write("SEC_MIXER_" + name[10:], raw)
        if name in REINIT:
            self._reinit()
        self._send_param(i)  # with the SYS_ID in force after the change
        self.log.append(("set", name))

    def _changes(self, i: int, raw: bytes) -> bool:
        if self.kinds[i] == "int":
            return raw != self.ram[i]
        return bool(self._decode(i, raw) != self._decode(i, self.ram[i]))

    def _write(self, name: str, raw: bytes, echo: bool = True) -> None:
        i = self.index[name]
        if self._changes(i, raw):
            self.ram[i] = raw
            if echo:
                self._send_param(i)

    def _secondary_valid(self) -> bool:
        return 0 <= int(self.get_raw("SECONDARY_MIXER")) <= 11

    def get_raw(self, name: str) -> int | float:
        i = self.index[name]
        return self._decode(i, self.ram[i])

    def _computed(self, mixer_id: int, as_secondary: bool = False) -> list[list[bytes]]:
        """The matrix of canned mixer ``mixer_id`` as this board applies it, as raw float32
        (``[r][c]``): inverted by the board (ids 0..8, and any canned secondary) in its own
        arithmetic, or the fixed-wing table copied."""
        matrix = canned_mixer(mixer_id, as_secondary=as_secondary).matrix
        if self.arithmetic == "firmware":
            matrix = _firmware_matrix(mixer_id, "secondary" if as_secondary else "primary")
        inverted = as_secondary or mixer_id <= 8
        out = []
        for r in range(10):
            row = []
            for c in range(10):
                x = np.float32(matrix[r, c])
                if inverted and self.arithmetic == "h7" and x != 0.0:
                    away = np.float32(np.inf if (r + c) % 2 else -np.inf)
                    x = np.nextafter(np.nextafter(x, away), away)  # two float32 ulps off
                row.append(_f32_bytes(float(x)))
            out.append(row)
        return out

    def _reinit(self, echo: bool = True) -> None:
        primary = int(self.get_raw("PRIMARY_MIXER"))
        mirror = not self._secondary_valid()
        secondary = int(self.get_raw("SECONDARY_MIXER"))
        if 0 <= primary <= 10:
            if echo:
                self._text(6, "Inverting selected mixing matrix...")
            table = canned_mixer(primary)
            matrix = self._computed(primary)
            for k in range(10):
                self._write(
                    f"PRI_MIXER_OUT_{k}", struct.pack("<i", int(table.output_types[k])), echo
                )
            for k in range(10):
                self._write(f"PRI_MIXER_PWM_{k}", _f32_bytes(float(table.pwm_rate_hz[k])), echo)
            for c in range(10):
                for r in range(10):
                    self._write(f"PRI_MIXER_{r}_{c}", matrix[r][c], echo)
        elif primary != 11 and echo:
            self._text(3, "Invalid mixer choice for primary mixer")
        if mirror:  # the secondary is the primary as it now stands
            for c in range(10):
                for r in range(10):
                    raw = self.ram[self.index[f"PRI_MIXER_{r}_{c}"]]
                    self._write(f"SEC_MIXER_{r}_{c}", raw, echo)
        elif secondary != 11:  # a canned secondary: always inverted
            matrix = self._computed(secondary, as_secondary=True)
            for c in range(10):
                for r in range(10):
                    self._write(f"SEC_MIXER_{r}_{c}", matrix[r][c], echo)

    def _command(self, code: int, sender: int) -> None:
        self.log.append(("cmd", code))
        if self.armed:
            self._ack(code, 0)
            return
        if code == 5:
            self.ram = list(self.stored)
            self._ack(code, 1)
        elif code == 6:
            self.stored = list(self.ram)
            self._ack(code, 1)
        elif code == 7:
            self.ram = [self._encode(i, SCHEMA[n].default) for i, n in enumerate(self.names)]
            self._ack(code, 1)
        elif code == 8:
            self._ack(code, 1)
            self._boot()
        elif code == 10:
            self._send(192, VERSION.ljust(50, b"\0"))
            self._ack(code, 1)
        elif 0 <= code <= 4 or code == 9:
            self._ack(code, 1)
        else:
            self._ack(code, 0, sysid=sender)

    def _ack(self, code: int, success: int, sysid: int | None = None) -> None:
        if code not in self.drop_acks:
            self._send(189, bytes([code, success]), sysid=sysid)

    def _boot(self) -> None:
        self.ram = list(self.stored)
        self.dump_cursor = None
        self._reinit(echo=False)
        self.boots += 1

    def reboot(self) -> None:
        """Restart the board now (as ROSFLIGHT_CMD 8 does, without the ack): stored values, the
        mixer re-initialised silently."""
        with self.lock:
            self._boot()
