"""flightmix.board against the board emulator on loopback UDP (docs/firmware/board.md §9)."""

from __future__ import annotations

import json
import struct
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

pytest.importorskip("pymavlink")

from flightmix import cli
from flightmix.board._derived import TOLERANCE, boot_derived
from flightmix.board._link import BoardLink, LinkTimeouts
from flightmix.board._mavlink import Codec, decode_value, encode_value
from flightmix.board._push import push_params
from flightmix.board._transport import UdpTransport
from flightmix.errors import BoardRefusedError
from flightmix.firmware._canned import canned_mixer
from flightmix.params import dumps_params, load_params, loads_params
from flightmix.params._paramset import ParamSet
from flightmix.params._schema import SCHEMA

sys.path.insert(0, str(Path(__file__).parent))
from board_emulator import BoardEmulator, frame

ROOT = Path(__file__).resolve().parents[2]
QUAD_X = ROOT / "examples" / "params" / "quad_x.yaml"
VTAIL = ROOT / "examples" / "params" / "vtail-board.yaml"
FAST = LinkTimeouts(answer=2.0, ack=0.3)


@pytest.fixture
def board() -> Iterator[BoardEmulator]:
    with BoardEmulator() as emu:
        yield emu


def connect(emu: BoardEmulator, timeouts: LinkTimeouts = FAST) -> BoardLink:
    return BoardLink(UdpTransport(*emu.address), timeouts=timeouts)


def udp(emu: BoardEmulator) -> str:
    return f"127.0.0.1:{emu.address[1]}"


# -- codec ------------------------------------------------------------------------------------
def test_int_bytes_travel_in_the_float_field_unchanged() -> None:
    # -4194305 is a signalling-NaN pattern a float round trip quiets (docs/firmware/board.md §5)
    for value in (6, -1, 921600, -4194305, 2143289343):
        raw = encode_value(value, 6)
        assert decode_value(raw, 6) == value
        assert raw == struct.pack("<i", value)
    assert encode_value(5, 6) == b"\x05\x00\x00\x00"  # not 5.0f (1084227584 on the board)


def test_codec_reads_param_value_frames_split_and_skips_bad_ones() -> None:
    payload = struct.pack("<i", -1) + struct.pack("<HH", 333, 299) + b"RC_ARM_CHN".ljust(16, b"\0")
    good = frame(0, 1, 0, 22, payload + b"\x06")
    codec = Codec()
    assert codec.feed(good[:7]) == []
    (m,) = codec.feed(good[7:])
    p = m.fields["param"]
    assert (p.name, p.index, p.count, p.value(), m.compid) == ("RC_ARM_CHN", 299, 333, -1, 0)
    bad_crc = good[:-1] + bytes([good[-1] ^ 1])
    v2 = b"\xfd" + bytes([25, 0, 0, 0, 1, 0, 22, 0, 0]) + payload + b"\x06\0\0"  # MAVLink 2
    assert codec.feed(bad_crc + v2) == []
    status = frame(1, 7, 250, 191, struct.pack("<HhhBBBBB", 0, 0, 2, 1, 0, 0, 0, 2))
    (s,) = codec.feed(status)
    assert (s.msgid, s.sysid, s.fields["armed"]) == (191, 7, 1)


# -- pull -------------------------------------------------------------------------------------
def test_pull_is_complete_and_written_as_param_save_to_file(
    board: BoardEmulator, tmp_path: Path
) -> None:
    board.put("RC_ARM_CHN", -4194305)  # a bit pattern a float round trip would alter
    board.put("PID_ROLL_RATE_P", 0.123)
    out = tmp_path / "saved.yaml"
    assert cli.main(["board", "pull", "--udp", udp(board), "-o", str(out)]) == 0
    text = out.read_text()
    pulled = load_params(out)
    assert len(pulled) == 333
    assert pulled["RC_ARM_CHN"] == -4194305
    assert pulled["BAUD_RATE"] == 921600
    assert pulled["PID_ROLL_RATE_P"] == struct.unpack("<f", struct.pack("<f", 0.123))[0]
    assert dumps_params(pulled) == text  # round-trips byte for byte
    expected = ParamSet.defaults().updated({"RC_ARM_CHN": -4194305, "PID_ROLL_RATE_P": 0.123})
    assert text == dumps_params(expected)
    # never overwrites without --force
    assert cli.main(["board", "pull", "--udp", udp(board), "-o", str(out)]) == 2


@pytest.mark.parametrize("method", ["read", "list"])
def test_pull_from_a_board_with_another_system_id(method: str) -> None:
    with BoardEmulator(sysid=42, loss_in=0.2, loss_out=0.2) as emu:
        link = connect(emu)
        pulled = link.pull(method=method).decoded()
        assert link.sysid == 42
        assert pulled["SYS_ID"] == 42 and len(pulled) == 333
        assert pulled == {n: s.default for n, s in SCHEMA.items()} | {"SYS_ID": 42}


def test_pull_survives_a_dump_restarted_by_a_second_request(board: BoardEmulator) -> None:
    link = connect(board)
    sent = []

    def restart(done: int, total: int) -> None:
        if done >= 50 and not sent:
            sent.append(done)
            link.transport.send(link.codec.request_list(1))

    values = link.pull(restart, method="list")
    assert sent and len(values.values) == 333
    assert [p.index for p in values.values] == list(range(333))
    assert board.sent_param_values > 333 + 40  # the dump really restarted at index 0


def test_no_board_answering_names_the_port_and_the_wait(capsys: pytest.CaptureFixture[str]) -> None:
    with BoardEmulator() as emu:
        port = udp(emu)
    code = cli.main(["board", "pull", "--udp", port, "--timeout", "0.3", "-o", "/nonexistent/x"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1
    assert f"udp:{port}" in err and "no board answered (waited 0.3 s)" in err


# -- sets -------------------------------------------------------------------------------------
def test_unchanged_value_has_no_echo_but_verifies_by_reading_back(board: BoardEmulator) -> None:
    link = connect(board)
    (out,) = link.set_many([("PROP_CT", SCHEMA["PROP_CT"].default, 9)])
    assert out.confirmed
    assert ("set", "PROP_CT") not in board.log  # the board did not apply (or echo) anything


def test_unknown_name_and_wrong_type_are_silent_and_reported(board: BoardEmulator) -> None:
    link = connect(board, LinkTimeouts(answer=2.0, retries=1))
    unknown, wrong = link.set_many([("NO_SUCH_PARAM", 1.0, 9), ("NUM_MOTORS", 7.0, 9)])
    assert not unknown.confirmed and unknown.board_value is None
    assert not wrong.confirmed and board.get("NUM_MOTORS") == 4
    file = ParamSet(
        {"NO_SUCH_PARAM": 1.0, "NUM_MOTORS": 7.0, "PROP_CT": 0.08},
        {"NO_SUCH_PARAM": 9, "NUM_MOTORS": 9, "PROP_CT": 9},
    )
    report = push_params(link, file)
    assert report.not_on_board == ("NO_SUCH_PARAM",)
    assert report.wrong_type == (("NUM_MOTORS", 9, 6),)
    assert report.verified and not report.ok and report.exit_code == 1
    assert board.get("PROP_CT") == pytest.approx(0.08)
    assert any("NUM_MOTORS" in line for line in report.problems())


def test_primary_entry_is_mirrored_into_the_secondary(board: BoardEmulator) -> None:
    link = connect(board)
    report = push_params(link, ParamSet.from_mapping({"PRI_MIXER_2_5": 0.5}))
    assert report.ok
    assert board.get("SEC_MIXER_2_5") == 0.5
    causes = {c.name: c.cause for c in report.diff.changes}
    assert causes == {"PRI_MIXER_2_5": None, "SEC_MIXER_2_5": "mirror of PRI_MIXER_2_5"}


def test_canned_primary_overwrites_the_matrix_and_a_custom_push_survives_it(
    board: BoardEmulator,
) -> None:
    link = connect(board)
    (out,) = link.set_many([("PRIMARY_MIXER", 2, 6)])
    assert out.confirmed
    quad = canned_mixer("quad_x").matrix
    assert board.get("PRI_MIXER_3_0") == float(quad[3, 0]) != 0
    assert board.get("SEC_MIXER_3_0") == float(quad[3, 0])
    # A custom mixer onto that board: PRIMARY_MIXER = 11 goes first, then the entries.
    custom = {
        f"PRI_MIXER_{r}_{c}": 0.125 * (r + 1) * (1 if c % 2 else -1)
        for r in range(2, 6)
        for c in range(4)
    }
    file = ParamSet.from_mapping({"PRIMARY_MIXER": 11, **custom})
    report = push_params(link, file)
    assert report.ok and not report.mismatches
    for name, value in custom.items():
        assert board.get(name) == value
        assert board.get("SEC" + name[3:]) == value  # mirrored, secondary invalid


def test_push_with_twenty_percent_loss_both_ways_still_verifies(tmp_path: Path) -> None:
    file = load_params(QUAD_X)
    with BoardEmulator(loss_in=0.2, loss_out=0.2, seed=3) as emu:
        link = connect(emu, LinkTimeouts(answer=3.0, ack=0.3))
        report = push_params(link, file)
        assert report.ok, report.problems()
        derived = boot_derived({n: s.default for n, s in SCHEMA.items()} | dict(file.items()))
        for name, value in file.items():
            if name in derived:  # computed by the board itself, as flightmix computes it
                assert emu.get(name) == derived[name].value, name
                assert abs(value - derived[name].value) <= TOLERANCE, name
            else:
                assert emu.get(name) == value, name


def test_sysid_change_is_pushed_last_and_followed(board: BoardEmulator) -> None:
    link = connect(board)
    report = push_params(link, ParamSet.from_mapping({"SYS_ID": 5, "PROP_CT": 0.08}))
    assert report.ok
    assert board.sysid == 5 and link.sysid == 5


# -- refusals and the write -------------------------------------------------------------------
def test_armed_board_is_refused_before_anything_is_sent(board: BoardEmulator) -> None:
    board.armed = True
    link = connect(board)
    with pytest.raises(BoardRefusedError, match="armed"):
        push_params(link, ParamSet.from_mapping({"PROP_CT": 0.08}))
    assert not any(event == "set" for event, _ in board.log)
    assert board.get("PROP_CT") == SCHEMA["PROP_CT"].default
    assert cli.main(["board", "push", str(QUAD_X), "--udp", udp(board)]) == 2
    assert board.get("PRIMARY_MIXER") == 255


def test_wrong_sysid_says_which_one_answers(capsys: pytest.CaptureFixture[str]) -> None:
    with BoardEmulator(sysid=3) as emu:
        args = ["board", "diff", str(QUAD_X), "--udp", udp(emu), "--sysid", "1", "--timeout", "0.4"]
        assert cli.main(args) == 2
    err = capsys.readouterr().err
    assert "(system 1) sent no parameters; its traffic comes from system 3" in err


def test_pull_refuses_to_write_a_value_no_file_can_hold(
    board: BoardEmulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    board.put("PID_ROLL_RATE_D", float("nan"))  # the board stores NaN without complaint
    out = tmp_path / "saved.yaml"
    assert cli.main(["board", "pull", "--udp", udp(board), "-o", str(out)]) == 2
    assert "PID_ROLL_RATE_D" in capsys.readouterr().err
    assert not out.exists()


def test_write_after_verification_is_stored(board: BoardEmulator) -> None:
    report = push_params(connect(board), load_params(QUAD_X), write=True)
    assert report.ok and report.written
    assert board.stored_value("PRIMARY_MIXER") == 2
    assert board.stored_value("PRI_MIXER_2_0") == float(canned_mixer(2).matrix[2, 0])


def test_write_ack_that_never_comes_times_out(board: BoardEmulator) -> None:
    board.drop_acks = {6}
    report = push_params(connect(board), ParamSet.from_mapping({"PROP_CT": 0.08}), write=True)
    assert report.verified and not report.ok and report.written is False
    assert report.write_error is not None
    assert "no acknowledgement of WRITE_PARAMS within 0.9 s" in report.write_error
    assert [d for e, d in board.log if e == "cmd"] == [6, 6, 6]  # resent, then given up


def test_cli_push_refuses_a_file_check_finds_errors_in(
    board: BoardEmulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("- {name: PRIMARY_MIXER, type: 6, value: 200}\n")
    assert cli.main(["board", "push", str(bad), "--udp", udp(board)]) == 2
    err = capsys.readouterr().err
    assert "flightmix check finds" in err and "--force" in err and err.count("\n") == 1
    assert board.get("PRIMARY_MIXER") == 255


def test_cli_push_and_diff_json(board: BoardEmulator, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["board", "diff", str(QUAD_X), "--udp", udp(board), "--json"]) == 1
    before = json.loads(capsys.readouterr().out)
    assert before["mixer"]["primary_mixer"] == [255, 2]
    assert cli.main(["board", "push", str(QUAD_X), "--udp", udp(board), "--dry-run"]) == 0
    assert board.get("PRIMARY_MIXER") == 255  # dry run sent nothing
    capsys.readouterr()
    assert cli.main(["board", "push", str(QUAD_X), "--udp", udp(board), "--write", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["verified"] and report["write"]["written"] and report["ok"]
    assert cli.main(["board", "diff", str(QUAD_X), "--udp", udp(board)]) == 0
    assert "changes nothing" in capsys.readouterr().out


def test_pushed_file_pulls_back_identical(board: BoardEmulator, tmp_path: Path) -> None:
    assert push_params(connect(board), load_params(VTAIL)).ok
    out = tmp_path / "back.yaml"
    assert cli.main(["board", "pull", "--udp", udp(board), "-o", str(out)]) == 0
    assert loads_params(out.read_text()) == load_params(VTAIL)


def test_serial_transport_through_a_pseudo_terminal(board: BoardEmulator) -> None:
    """The serial path (pyserial) end to end: a pty bridged to the emulator's UDP socket."""
    import os
    import select
    import socket
    import threading

    pytest.importorskip("serial")
    from flightmix.board._transport import SerialTransport

    master, slave = os.openpty()
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    stop = threading.Event()

    def bridge() -> None:
        while not stop.is_set():
            ready, _, _ = select.select([master, sock], [], [], 0.05)
            if master in ready:
                sock.sendto(os.read(master, 4096), board.address)
            if sock in ready:
                os.write(master, sock.recv(65536))

    thread = threading.Thread(target=bridge, daemon=True)
    thread.start()
    try:
        import tty

        tty.setraw(slave)
        link = BoardLink(SerialTransport(os.ttyname(slave), 921600), timeouts=FAST)
        report = push_params(link, ParamSet.from_mapping({"PRI_MIXER_1_1": 0.5}))
        link.close()
        assert report.ok and board.get("SEC_MIXER_1_1") == 0.5
    finally:
        stop.set()
        thread.join(2)
        sock.close()
        os.close(master)
        os.close(slave)
