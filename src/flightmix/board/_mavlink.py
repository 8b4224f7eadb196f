"""MAVLink 1 framing for the ROSflight board (docs/firmware/board.md §1-3), on pymavlink.

Every message is packed and parsed by the code pymavlink generates for the firmware's dialect
(:mod:`flightmix.board._dialect`: ``rosflight.xml`` and the generated ``rosflight.py``), so the
message ids, layouts and CRC_EXTRA bytes are the dialect's. The board speaks MAVLink 1 only: the
generated parser also accepts MAVLink 2 frames, which are dropped here as the board drops them.
Parameter values travel as their raw four bytes (an INT32 is bit-cast into the float field): they
are read and written as the int32 of those bytes, never through a host float.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Any

from flightmix.board._dialect import rosflight as dialect
from flightmix.errors import ParamError

# -- message ids (the dialect's) ----------------------------------------------------------------
HEARTBEAT: int = dialect.MAVLINK_MSG_ID_HEARTBEAT
PARAM_REQUEST_READ: int = dialect.MAVLINK_MSG_ID_PARAM_REQUEST_READ
PARAM_REQUEST_LIST: int = dialect.MAVLINK_MSG_ID_PARAM_REQUEST_LIST
PARAM_VALUE: int = dialect.MAVLINK_MSG_ID_PARAM_VALUE
PARAM_SET: int = dialect.MAVLINK_MSG_ID_PARAM_SET
ROSFLIGHT_CMD: int = dialect.MAVLINK_MSG_ID_ROSFLIGHT_CMD
ROSFLIGHT_CMD_ACK: int = dialect.MAVLINK_MSG_ID_ROSFLIGHT_CMD_ACK
ROSFLIGHT_STATUS: int = dialect.MAVLINK_MSG_ID_ROSFLIGHT_STATUS
ROSFLIGHT_VERSION: int = dialect.MAVLINK_MSG_ID_ROSFLIGHT_VERSION
STATUSTEXT: int = dialect.MAVLINK_MSG_ID_STATUSTEXT

#: MAV_PARAM_TYPE of the INT32 parameters (every other parameter of the board is REAL32).
TYPE_INT32: int = dialect.MAV_PARAM_TYPE_INT32

#: Component id of the board's messages (PARAM_VALUE comes from component 0).
BOARD_COMPID: int = dialect.MAV_COMP_ID_ROSFLIGHT_FIRMWARE

#: WRITE_PARAMS and the other ROSFLIGHT_CMD codes flightmix sends.
CMD_WRITE_PARAMS: int = dialect.ROSFLIGHT_CMD_WRITE_PARAMS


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


def _bits_layout(message: type[dialect.MAVLink_message]) -> struct.Struct:
    """The generated wire layout of ``message`` with each float read as the int32 of its bytes."""
    layout: struct.Struct = message.unpacker
    return struct.Struct(layout.format.replace("f", "i"))


class _ParamSetBits(dialect.MAVLink_param_set_message):
    """The generated PARAM_SET, its ``param_value`` given as the int32 of the four bytes to send.

    Same message, id, CRC_EXTRA and wire layout; only the float field is packed with ``i`` so a
    bit pattern goes out unchanged (a host float would quiet signalling-NaN patterns, e.g. the
    ints -8388607..-4194305; docs/firmware/board.md §5).
    """

    unpacker = _bits_layout(dialect.MAVLink_param_set_message)


_PARAM_VALUE_BITS = _bits_layout(dialect.MAVLink_param_value_message)


class _Sink:
    """Where the generated :class:`MAVLink` object writes each packed frame."""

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
        self._mav = dialect.MAVLink(self._sink, srcSystem=sysid, srcComponent=compid)
        self._mav.robust_parsing = True

    # -- encoding -----------------------------------------------------------------------------
    def _frame(self, message: dialect.MAVLink_message) -> bytes:
        self._mav.send(message)
        data = bytes(self._sink.out)
        self._sink.out.clear()
        return data

    def heartbeat(self) -> bytes:
        """A HEARTBEAT (all fields zero, as rosflight_io sends)."""
        return self._frame(dialect.MAVLink_heartbeat_message(0, 0, 0, 0, 0, 0))

    def request_list(self, target: int) -> bytes:
        """PARAM_REQUEST_LIST to system ``target``."""
        return self._frame(self._mav.param_request_list_encode(target, 0))

    def request_read(self, target: int, index: int = -1, name: str = "") -> bytes:
        """PARAM_REQUEST_READ by ``index`` (>= 0) or by ``name`` (index -1)."""
        return self._frame(self._mav.param_request_read_encode(target, 0, name_field(name), index))

    def param_set(self, target: int, name: str, raw: bytes, type_code: int) -> bytes:
        """PARAM_SET of ``name`` to the raw four bytes ``raw`` with ``type_code``."""
        bits = int.from_bytes(raw, "little", signed=True)
        return self._frame(_ParamSetBits(target, 0, name_field(name), bits, type_code))

    def command(self, code: int) -> bytes:
        """ROSFLIGHT_CMD ``code``."""
        return self._frame(self._mav.rosflight_cmd_encode(code))

    # -- decoding -----------------------------------------------------------------------------
    def feed(self, data: bytes) -> list[Received]:
        """Every complete, valid MAVLink 1 message in ``data`` (plus what was buffered)."""
        out: list[Received] = []
        for m in self._mav.parse_buffer(data) or []:
            got = _received(m)
            if got is not None:
                out.append(got)
        return out


def _received(m: dialect.MAVLink_message) -> Received | None:
    """``m`` as a :class:`Received`; ``None`` for bad data, unknown ids and MAVLink 2 frames."""
    if isinstance(m, dialect.MAVLink_bad_data | dialect.MAVLink_unknown):
        return None
    if m.get_msgbuf()[0] != dialect.PROTOCOL_MARKER_V1:
        return None  # the board ignores MAVLink 2; so does flightmix
    header = m.get_header()
    payload = bytes(m.get_payload() or b"")
    fields: dict[str, Any] = {name: getattr(m, name) for name in m.fieldnames}
    fields["payload"] = payload
    if m.get_msgId() == PARAM_VALUE:
        size = _PARAM_VALUE_BITS.size
        bits = dict(
            zip(
                m.ordered_fieldnames,
                _PARAM_VALUE_BITS.unpack(payload[:size].ljust(size, b"\0")),
                strict=True,
            )
        )
        raw = int(bits["param_value"]).to_bytes(4, "little", signed=True)
        name, index, count, type_code = (
            fields[k] for k in ("param_id", "param_index", "param_count", "param_type")
        )
        fields["param"] = ParamValue(name, index, count, type_code, raw)
    return Received(m.get_msgId(), header.srcSystem, header.srcComponent, header.seq, fields)
