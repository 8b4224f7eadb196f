"""MAVLink 1 framing for the ROSflight board (board-link.md sections 1-3), on pymavlink.

pymavlink's ``common`` dialect (MAVLink 1.0) frames and checks every message; the parameter
messages, HEARTBEAT and STATUSTEXT are common ones. The ROSflight-specific messages (ids 188-196)
are defined here from the contract's table; id 192 means another message in ``common``, so those
ids are decoded here before pymavlink sees them. Parameter values travel as their raw four bytes
(an INT32 is bit-cast into the float field): they are read from, and written to, the payload
directly, never through a host float.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Any

from pymavlink.dialects.v10 import common as mavcommon

from flightmix.errors import ParamError

# -- message ids, CRC_EXTRA and payload layouts (board-link.md section 3) -----------------------
HEARTBEAT = 0
PARAM_REQUEST_READ = 20
PARAM_REQUEST_LIST = 21
PARAM_VALUE = 22
PARAM_SET = 23
ROSFLIGHT_CMD = 188
ROSFLIGHT_CMD_ACK = 189
ROSFLIGHT_STATUS = 191
ROSFLIGHT_VERSION = 192
STATUSTEXT = 253

#: ROSflight-specific messages decoded here: id -> (CRC_EXTRA, struct layout).
_ROSFLIGHT: dict[int, tuple[int, struct.Struct]] = {
    ROSFLIGHT_CMD: (249, struct.Struct("<B")),
    ROSFLIGHT_CMD_ACK: (113, struct.Struct("<BB")),
    ROSFLIGHT_STATUS: (12, struct.Struct("<HhhBBBBB")),
    ROSFLIGHT_VERSION: (134, struct.Struct("<50s")),
    196: (10, struct.Struct("<IIII")),
}
#: Telemetry ids in the ROSflight range that a parameter client only skips (id -> CRC_EXTRA).
_SKIPPED = {
    180: 90,
    181: 67,
    182: 218,
    183: 206,
    184: 169,
    187: 60,
    190: 181,
    193: 1,
    195: 65,
    197: 221,
    199: 48,
}

#: MAV_PARAM_TYPE codes the board uses.
TYPE_INT32 = 6

#: Component id of the board's messages (PARAM_VALUE comes from component 0).
BOARD_COMPID = 250

#: WRITE_PARAMS and the other ROSFLIGHT_CMD codes flightmix sends.
CMD_WRITE_PARAMS = 6


@dataclass(frozen=True)
class Received:
    """A message from the board: id, sender ids, sequence number and the decoded fields."""

    msgid: int
    sysid: int
    compid: int
    seq: int
    fields: dict[str, Any]


@dataclass(frozen=True)
class ParamValue:
    """A PARAM_VALUE: name, index, count, MAV_PARAM_TYPE and the raw four bytes of the value."""

    name: str
    index: int
    count: int
    type_code: int
    raw: bytes

    def value(self) -> int | float:
        """The value decoded from the raw bytes: int32 for type 6, float32 otherwise."""
        return decode_value(self.raw, self.type_code)


def decode_value(raw: bytes, type_code: int) -> int | float:
    """``raw`` (4 bytes, little-endian) as the board means it.

    >>> decode_value(bytes([0xFF] * 4), 6), decode_value(bytes.fromhex("00100e00"), 6)
    (-1, 921600)
    """
    if type_code == TYPE_INT32:
        return int.from_bytes(raw, "little", signed=True)
    value: float = struct.unpack("<f", raw)[0]
    return value


def encode_value(value: int | float, type_code: int) -> bytes:
    """The raw four bytes of ``value`` for the ``param_value`` field (ints bit-cast).

    >>> encode_value(6, 6).hex(), encode_value(-1, 6).hex(), encode_value(0.5, 9).hex()
    ('06000000', 'ffffffff', '0000003f')
    """
    if type_code == TYPE_INT32:
        return int(value).to_bytes(4, "little", signed=True)
    return struct.pack("<f", float(value))


def name_field(name: str) -> bytes:
    """``name`` as the 16-byte ``param_id`` field (no NUL for 16-character names)."""
    raw = name.encode("ascii")
    if len(raw) > 16:
        raise ParamError(f"parameter name {name!r} is longer than 16 characters")
    return raw.ljust(16, b"\0")


class _Raw(mavcommon.MAVLink_message):  # type: ignore[misc]
    """A message given as its payload bytes, framed by pymavlink with its CRC_EXTRA."""

    def __init__(self, msgid: int, crc_extra: int, payload: bytes) -> None:
        super().__init__(msgid, f"RAW_{msgid}")
        self._raw_payload = payload
        self._raw_crc_extra = crc_extra

    def pack(self, mav: Any, force_mavlink1: bool = False) -> bytes:
        packed: bytes = self._pack(mav, self._raw_crc_extra, self._raw_payload, force_mavlink1=True)
        return packed


class _Sink:
    def __init__(self) -> None:
        self.out = bytearray()

    def write(self, data: bytes) -> None:
        self.out += data


class Codec:
    """Encode requests and decode the board's byte stream (MAVLink 1 only).

    Parameters
    ----------
    sysid, compid
        The ids flightmix sends as (any; the board does not check them).
    """

    def __init__(self, sysid: int = 255, compid: int = 190) -> None:
        self._sink = _Sink()
        self._mav = _Parser(self._sink, srcSystem=sysid, srcComponent=compid)
        self._mav.robust_parsing = True

    # -- encoding -----------------------------------------------------------------------------
    def _frame(self, msgid: int, crc_extra: int, payload: bytes) -> bytes:
        self._mav.send(_Raw(msgid, crc_extra, payload))
        data = bytes(self._sink.out)
        self._sink.out.clear()
        return data

    def heartbeat(self) -> bytes:
        """A HEARTBEAT (all fields zero, as rosflight_io sends)."""
        return self._frame(HEARTBEAT, 50, struct.pack("<IBBBBB", 0, 0, 0, 0, 0, 0))

    def request_list(self, target: int) -> bytes:
        """PARAM_REQUEST_LIST to system ``target``."""
        return self._frame(PARAM_REQUEST_LIST, 159, struct.pack("<BB", target, 0))

    def request_read(self, target: int, index: int = -1, name: str = "") -> bytes:
        """PARAM_REQUEST_READ by ``index`` (>= 0) or by ``name`` (index -1)."""
        return self._frame(
            PARAM_REQUEST_READ, 214, struct.pack("<hBB16s", index, target, 0, name_field(name))
        )

    def param_set(self, target: int, name: str, raw: bytes, type_code: int) -> bytes:
        """PARAM_SET of ``name`` to the raw four bytes ``raw`` with ``type_code``."""
        return self._frame(
            PARAM_SET, 168, raw + struct.pack("<BB16sB", target, 0, name_field(name), type_code)
        )

    def command(self, code: int) -> bytes:
        """ROSFLIGHT_CMD ``code``."""
        return self._frame(ROSFLIGHT_CMD, 249, struct.pack("<B", code))

    # -- decoding -----------------------------------------------------------------------------
    def feed(self, data: bytes) -> list[Received]:
        """Every complete, valid MAVLink 1 message in ``data`` (plus what was buffered)."""
        out: list[Received] = []
        msgs = self._mav.parse_buffer(data) or []
        for m in msgs:
            got = _received(m)
            if got is not None:
                out.append(got)
        return out


class _Parser(mavcommon.MAVLink):  # type: ignore[misc]
    """pymavlink's parser with the ROSflight ids decoded from the contract's table."""

    def decode(self, msgbuf: bytearray) -> Any:
        if msgbuf[0] != mavcommon.PROTOCOL_MARKER_V1:
            raise mavcommon.MAVError("MAVLink 2 frame: the board speaks MAVLink 1 only")
        msgid = msgbuf[5]
        if msgid in _ROSFLIGHT or msgid in _SKIPPED:
            crc_extra = _ROSFLIGHT[msgid][0] if msgid in _ROSFLIGHT else _SKIPPED[msgid]
            crc = mavcommon.x25crc(msgbuf[1:-2])
            crc.accumulate(bytes([crc_extra]))
            if crc.crc != struct.unpack("<H", msgbuf[-2:])[0]:
                raise mavcommon.MAVError(f"bad CRC in message {msgid}")
            return _RosflightMessage(msgbuf)
        return super().decode(msgbuf)


class _RosflightMessage:
    """A ROSflight-specific message checked by :class:`_Parser` (header and payload bytes)."""

    def __init__(self, msgbuf: bytearray) -> None:
        self.msgbuf = bytes(msgbuf)


def _received(m: Any) -> Received | None:
    if isinstance(m, _RosflightMessage):
        buf = m.msgbuf
        _, _, seq, sysid, compid, msgid = buf[:6]
        payload = buf[6:-2]
        fields: dict[str, Any] = {"payload": payload}
        if msgid in _ROSFLIGHT:
            layout = _ROSFLIGHT[msgid][1]
            values = layout.unpack(payload[: layout.size].ljust(layout.size, b"\0"))
            fields.update(_named_fields(msgid, values))
        return Received(msgid, sysid, compid, seq, fields)
    if isinstance(m, mavcommon.MAVLink_bad_data | mavcommon.MAVLink_unknown):
        return None
    header = m.get_header()
    msgid = m.get_msgId()
    payload = bytes(m.get_payload() or b"")
    fields = {"payload": payload}
    if msgid == PARAM_VALUE:
        raw = payload[:4].ljust(4, b"\0")
        count, index = struct.unpack("<HH", payload[4:8].ljust(4, b"\0"))
        name = payload[8:24].split(b"\0", 1)[0].decode("ascii", errors="replace")
        type_code = payload[24] if len(payload) > 24 else 0
        fields["param"] = ParamValue(name, index, count, type_code, raw)
    elif msgid == STATUSTEXT:
        fields["severity"] = payload[0] if payload else 0
        fields["text"] = payload[1:51].split(b"\0", 1)[0].decode("ascii", errors="replace")
    return Received(msgid, header.srcSystem, header.srcComponent, header.seq, fields)


def _named_fields(msgid: int, values: tuple[Any, ...]) -> dict[str, Any]:
    if msgid == ROSFLIGHT_CMD_ACK:
        return {"command": values[0], "success": values[1]}
    if msgid == ROSFLIGHT_STATUS:
        keys = (
            "rc_override",
            "num_errors",
            "loop_time_us",
            "armed",
            "failsafe",
            "offboard",
            "error_code",
            "control_mode",
        )
        return dict(zip(keys, values, strict=True))
    if msgid == ROSFLIGHT_VERSION:
        return {"version": values[0].split(b"\0", 1)[0].decode("ascii", errors="replace")}
    if msgid == ROSFLIGHT_CMD:
        return {"command": values[0]}
    return {"values": values}
