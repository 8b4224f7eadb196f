"""The MAVLink dialect (issue 23, item 4): pymavlink's generated code for ``rosflight.xml`` packs
and parses every board message, with the firmware's message ids and CRC_EXTRA bytes.

The tables below are the literals ``board/_mavlink.py`` held before it was generated (hand-packed
frames, CRC_EXTRA per id) and the frames that code packed; the generated code must give the same.
"""

from __future__ import annotations

import struct
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

from flightmix.board._dialect import GENERATED, XML, generate
from flightmix.board._dialect import rosflight as dialect
from flightmix.board._mavlink import Codec, encode_value

#: id -> (name, CRC_EXTRA, payload length), from the hand-written tables of board/_mavlink.py and
#: the board emulator (docs/firmware/board.md §3).
BEFORE = {
    0: ("HEARTBEAT", 50, 9),
    20: ("PARAM_REQUEST_READ", 214, 20),
    21: ("PARAM_REQUEST_LIST", 159, 2),
    22: ("PARAM_VALUE", 220, 25),
    23: ("PARAM_SET", 168, 23),
    111: ("TIMESYNC", 34, 16),
    180: ("OFFBOARD_CONTROL", 90, 43),
    181: ("SMALL_IMU", 67, 36),
    182: ("SMALL_MAG", 218, 12),
    183: ("SMALL_BARO", 206, 12),
    184: ("DIFF_PRESSURE", 169, 12),
    187: ("SMALL_RANGE", 60, 13),
    188: ("ROSFLIGHT_CMD", 249, 1),
    189: ("ROSFLIGHT_CMD_ACK", 113, 2),
    190: ("ROSFLIGHT_OUTPUT_RAW", 181, 64),
    191: ("ROSFLIGHT_STATUS", 12, 11),
    192: ("ROSFLIGHT_VERSION", 134, 50),
    193: ("ROSFLIGHT_AUX_CMD", 1, 70),
    195: ("EXTERNAL_ATTITUDE", 65, 16),
    196: ("ROSFLIGHT_HARD_ERROR", 10, 16),
    197: ("ROSFLIGHT_GNSS", 221, 66),
    199: ("ROSFLIGHT_BATTERY_STATUS", 48, 8),
    253: ("STATUSTEXT", 83, 51),
}

#: Frames the hand-packing Codec produced (a fresh Codec each: sequence 0, sysid 255, comp 190).
FRAMES: list[tuple[Callable[[Codec], bytes], str]] = [
    (lambda c: c.heartbeat(), "fe0900ffbe000000000000000000009a2a"),
    (lambda c: c.request_list(1), "fe0200ffbe150100a12e"),
    (lambda c: c.request_list(42), "fe0200ffbe152a003c04"),
    (
        lambda c: c.request_read(1, index=5),
        "fe1400ffbe140500010000000000000000000000000000000000dce0",
    ),
    (
        lambda c: c.request_read(1, name="SYS_ID"),
        "fe1400ffbe14ffff01005359535f4944000000000000000000003091",
    ),
    (  # a 16-character name: no NUL
        lambda c: c.request_read(7, name="RC_MAX_PITCHRATE"),
        "fe1400ffbe14ffff070052435f4d41585f5049544348524154455850",
    ),
    (
        lambda c: c.param_set(1, "PID_ROLL_RATE_P", encode_value(0.123, 9), 9),
        "fe1700ffbe176de7fb3d01005049445f524f4c4c5f524154455f500009a88b",
    ),
    (  # a signalling-NaN bit pattern, which a host float would quiet
        lambda c: c.param_set(1, "RC_ARM_CHN", encode_value(-4194305, 6), 6),
        "fe1700ffbe17ffffbfff010052435f41524d5f43484e000000000000069c2a",
    ),
    (
        lambda c: c.param_set(5, "OFFBOARD_TIMEOUT", encode_value(2143289343, 6), 6),
        "fe1700ffbe17ffffbf7f05004f4646424f4152445f54494d454f55540624b3",
    ),
    (
        lambda c: c.param_set(1, "PID_ROLL_RATE_D", encode_value(float("nan"), 9), 9),
        "fe1700ffbe170000c07f01005049445f524f4c4c5f524154455f440009a638",
    ),
    (lambda c: c.command(6), "fe0100ffbebc06a1c7"),
    (lambda c: c.command(8), "fe0100ffbebc08b15d"),
]


def test_generated_ids_and_crc_extra_are_the_firmware_ones() -> None:
    got = {
        i: (m.msgname, m.crc_extra, m.unpacker.size)
        for i, m in dialect.mavlink_map.items()
        if i in BEFORE
    }
    assert got == BEFORE
    # the two telemetry messages of the common dialect the firmware also sends
    assert dialect.mavlink_map[31].crc_extra == 246  # ATTITUDE_QUATERNION
    assert dialect.mavlink_map[65].crc_extra == 118  # RC_CHANNELS
    assert dialect.WIRE_PROTOCOL_VERSION == "1.0"


@pytest.mark.parametrize("pack, before", FRAMES, ids=[f"frame{i}" for i in range(len(FRAMES))])
def test_frames_are_byte_identical_to_the_hand_packed_ones(
    pack: Callable[[Codec], bytes], before: str
) -> None:
    assert pack(Codec()).hex() == before


def test_frames_decode_back_through_the_generated_parser() -> None:
    codec = Codec()
    sender = Codec(sysid=1, compid=0)
    raw = encode_value(-4194305, 6)
    frame = sender.param_set(1, "RC_ARM_CHN", raw, 6)
    (m,) = codec.feed(frame)
    assert (m.msgid, m.sysid, m.compid) == (23, 1, 0)
    assert m.fields["param_id"] == "RC_ARM_CHN" and m.fields["payload"][:4] == raw
    assert struct.pack("<i", -4194305) == raw


def test_regenerating_from_the_xml_gives_the_shipped_module(tmp_path: Path) -> None:
    pytest.importorskip("pymavlink")
    out = generate(tmp_path / GENERATED.name)
    assert out.read_text(encoding="utf-8") == GENERATED.read_text(encoding="utf-8"), (
        f"{GENERATED.name} is not what mavgen makes of {XML.name}: "
        "run python -m flightmix.board._dialect"
    )


def test_no_literal_crc_extra_or_private_pymavlink_api_in_the_board_code() -> None:
    board = Path(__file__).resolve().parents[2] / "src" / "flightmix" / "board"
    for path in board.glob("*.py"):
        text = path.read_text(encoding="utf-8")
        for needle in ("._pack", "_pack(", "def decode(", "x25crc", "crc_extra ="):
            assert needle not in text, f"{path.name}: {needle}"


def test_board_messages_decode_with_the_field_names_the_link_reads() -> None:
    sys.path.insert(0, str(Path(__file__).parent))
    from board_emulator import frame

    codec = Codec()
    said = b"Inverting selected mixing matrix...".ljust(50, b"\0")
    stream = (
        frame(1, 1, 250, 189, bytes([6, 1]))
        + frame(2, 1, 250, 253, bytes([6]) + said)
        + frame(3, 1, 250, 192, b"latest-0-ge8cf6a0f".ljust(50, b"\0"))
        + frame(4, 1, 250, 181, bytes(36))  # telemetry: decoded, from the board's component
    )
    ack, text, version, imu = codec.feed(stream)
    assert (ack.msgid, ack.fields["command"], ack.fields["success"]) == (189, 6, 1)
    assert text.fields["text"] == "Inverting selected mixing matrix..."
    assert text.fields["severity"] == 6
    assert version.fields["version"] == "latest-0-ge8cf6a0f"
    assert (imu.msgid, imu.sysid, imu.compid, imu.seq) == (181, 1, 250, 4)


def test_a_valid_mavlink2_frame_is_dropped_as_the_board_drops_it() -> None:
    pytest.importorskip("pymavlink")
    from pymavlink.dialects.v20 import common as v2

    out = bytearray()

    class Sink:
        def write(self, data: bytes) -> None:
            out.extend(data)

    v2.MAVLink(Sink(), srcSystem=1, srcComponent=0).param_request_list_send(1, 0)
    assert out[0] == 0xFD
    assert Codec().feed(bytes(out)) == []
    assert len(Codec().feed(Codec(sysid=1).request_list(1))) == 1
