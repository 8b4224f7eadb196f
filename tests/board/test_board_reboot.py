"""The board across a reboot: entries the firmware computes itself at boot (issue 21, item 5).

The emulator's reboot re-derives the mixer as ``Mixer::init_mixing`` does; its ``"h7"`` board
rounds the inversion differently (a few float32 ulps), as the STM32H7 build does.
"""

from __future__ import annotations

import json
import struct
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pymavlink")

from flightmix import cli
from flightmix.board._derived import TOLERANCE, boot_derived
from flightmix.board._link import BoardLink, LinkTimeouts
from flightmix.board._push import push_params
from flightmix.board._transport import UdpTransport
from flightmix.firmware._canned import canned_mixer
from flightmix.params import dumps_params, load_params
from flightmix.params._paramset import ParamSet
from flightmix.params._schema import SCHEMA

sys.path.insert(0, str(Path(__file__).parent))
from board_emulator import BoardEmulator

ROOT = Path(__file__).resolve().parents[2]
QUAD_X = ROOT / "examples" / "params" / "quad_x.yaml"
FAST = LinkTimeouts(answer=2.0, ack=0.3)


@pytest.fixture(params=["x86", "h7"])
def board(request: pytest.FixtureRequest) -> Iterator[BoardEmulator]:
    with BoardEmulator(arithmetic=request.param) as emu:
        yield emu


def udp(emu: BoardEmulator) -> str:
    return f"127.0.0.1:{emu.address[1]}"


def connect(emu: BoardEmulator) -> BoardLink:
    return BoardLink(UdpTransport(*emu.address), timeouts=FAST)


def f32(x: float) -> float:
    return float(struct.unpack("<f", struct.pack("<f", x))[0])


def ulps(x: float, n: int) -> float:
    """``x`` moved by ``n`` float32 ulps (0 stays 0)."""
    if x == 0.0:
        return 0.0
    y = np.float32(x)
    for _ in range(abs(n)):
        y = np.nextafter(y, np.float32(np.inf if n > 0 else -np.inf), dtype=np.float32)
    return float(y)


def computed_entries(params: ParamSet) -> list[str]:
    state = {n: s.default for n, s in SCHEMA.items()} | dict(params.items())
    return [n for n in boot_derived(state) if n in params and params[n] != 0]


def exact_quad_x(tmp_path: Path) -> Path:
    """examples/params/quad_x.yaml with every matrix entry as flightmix derives it now (the file
    in the repository may hold the bits of an older inversion)."""
    file = load_params(QUAD_X)
    matrix = canned_mixer(2).matrix
    entries = {
        f"{p}_MIXER_{r}_{c}": float(matrix[r, c])
        for p in ("PRI", "SEC")
        for r in range(10)
        for c in range(10)
    }
    path = tmp_path / "quad_x.yaml"
    path.write_text(dumps_params(file.updated(entries)))
    return path


def test_the_h7_board_really_holds_other_bits_after_a_reboot(tmp_path: Path) -> None:
    """The premise: without knowing what the board derives, a diff would report these."""
    file = load_params(exact_quad_x(tmp_path))
    with BoardEmulator(arithmetic="h7") as emu:
        assert push_params(connect(emu), file, write=True).ok
        emu.reboot()
        names = computed_entries(file)
        differ = [n for n in names if emu.get(n) != file[n]]
        assert len(differ) == 32  # 16 primary entries + their 16 secondary mirrors
        assert all(0 < abs(emu.get(n) - file[n]) <= TOLERANCE for n in differ)


def test_the_example_file_pushed_written_rebooted_diffs_as_no_change(
    board: BoardEmulator, capsys: pytest.CaptureFixture[str]
) -> None:
    """The issue's case, with the repository's own example, whatever bits it holds."""
    assert cli.main(["board", "push", str(QUAD_X), "--udp", udp(board), "--write"]) == 0
    assert "stored to flash (WRITE_PARAMS acknowledged)" in capsys.readouterr().out
    board.reboot()
    assert cli.main(["board", "diff", str(QUAD_X), "--udp", udp(board)]) == 0
    assert "changes nothing" in capsys.readouterr().out


def test_push_write_reboot_diff_reports_no_change(
    board: BoardEmulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = str(exact_quad_x(tmp_path))
    assert cli.main(["board", "push", path, "--udp", udp(board), "--write"]) == 0
    push_out = capsys.readouterr().out
    assert "verified" in push_out and "stored to flash" in push_out
    assert cli.main(["board", "push", path, "--udp", udp(board), "--dry-run"]) == 0
    capsys.readouterr()
    boots = board.boots
    assert cli.main(["board", "diff", path, "--udp", udp(board)]) == 0
    capsys.readouterr()
    board.reboot()
    assert board.boots == boots + 1
    assert cli.main(["board", "diff", path, "--udp", udp(board)]) == 0
    out = capsys.readouterr().out
    assert "changes nothing" in out
    if board.arithmetic == "h7":  # the board's own bits, and said so
        assert "32 entries derived by the board itself at boot from PRIMARY_MIXER = 2" in out
        assert "not a change" in out
    else:  # flightmix derives exactly what this board derives: nothing to say
        assert "derived by the board" not in out
    assert cli.main(["board", "diff", path, "--udp", udp(board), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["same"] and data["changes"] == []
    assert len(data["derived_by_board"]) == (32 if board.arithmetic == "h7" else 0)


def test_reboot_by_command_then_push_again_sends_nothing(
    board: BoardEmulator, tmp_path: Path
) -> None:
    file = load_params(exact_quad_x(tmp_path))
    link = connect(board)
    assert push_params(link, file, write=True).ok
    boots = board.boots
    assert link.command(8) is True  # REBOOT: the emulator restarts from its stored values
    # The board acks first and then restarts (as the firmware does): wait for the restart.
    deadline = time.monotonic() + 5.0
    while board.boots == boots and time.monotonic() < deadline:
        time.sleep(0.005)
    assert board.boots == boots + 1
    report = push_params(connect(board), file)
    assert report.ok and report.sets == 0, report.problems()
    assert len(report.derived) == (32 if board.arithmetic == "h7" else 0)


def test_file_from_another_inversion_survives_the_reboot(
    board: BoardEmulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A file whose canned entries are a few ulps off the firmware's (an older flightmix's
    float64 pseudo-inverse: the issue's PRI_MIXER_2_0 -0.9997999 against -0.9998)."""
    file = load_params(exact_quad_x(tmp_path))
    names = computed_entries(file)
    older = file.updated({n: ulps(float(file[n]), 3 if i % 2 else -3) for i, n in enumerate(names)})
    path = tmp_path / "older.yaml"
    path.write_text(dumps_params(older))
    assert cli.main(["board", "push", str(path), "--udp", udp(board), "--write"]) == 0
    capsys.readouterr()
    board.reboot()
    assert all(board.get(n) != older[n] for n in names)  # the board re-derived them
    assert cli.main(["board", "diff", str(path), "--udp", udp(board)]) == 0
    out = capsys.readouterr().out
    assert "changes nothing" in out
    assert f"{len(names)} entries derived by the board itself at boot" in out
    assert len(names) == 32


def test_real_changes_after_the_reboot_are_still_reported(
    board: BoardEmulator, capsys: pytest.CaptureFixture[str]
) -> None:
    assert push_params(connect(board), load_params(QUAD_X), write=True).ok
    board.reboot()
    # A derived entry off by more than the tolerance (the board holds it in RAM).
    derived = float(canned_mixer(2).matrix[3, 1])
    board.put("PRI_MIXER_3_1", derived + 3 * TOLERANCE)
    # A parameter the firmware does not derive, off by its last bit.
    board.put("FAILSAFE_THR", ulps(0.3, 1))
    assert cli.main(["board", "diff", str(QUAD_X), "--udp", udp(board), "--json"]) == 1
    data = json.loads(capsys.readouterr().out)
    changed = {c["name"]: c for c in data["changes"]}
    assert set(changed) == {"PRI_MIXER_3_1", "FAILSAFE_THR"}
    assert changed["PRI_MIXER_3_1"]["before"] == pytest.approx(derived + 3 * TOLERANCE)
    assert changed["FAILSAFE_THR"]["after"] == f32(0.3)
    # ... and a push repairs them, the derived one back to a value within the tolerance.
    report = push_params(connect(board), load_params(QUAD_X))
    assert report.ok, report.problems()
    assert abs(board.get("PRI_MIXER_3_1") - derived) <= TOLERANCE
    assert board.get("FAILSAFE_THR") == f32(0.3)


def test_a_file_value_the_boot_overwrites_is_named_as_not_lasting(
    board: BoardEmulator, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    file = load_params(QUAD_X)
    off = f32(float(file["PRI_MIXER_2_1"]) + 1e-5)  # 10 x the tolerance: a real difference
    path = tmp_path / "off.yaml"
    path.write_text(dumps_params(file.updated({"PRI_MIXER_2_1": off})))
    assert cli.main(["board", "push", str(path), "--udp", udp(board), "--write"]) == 1
    err = capsys.readouterr().err
    assert "PRI_MIXER_2_1: the board computes this entry itself at every boot" in err
    assert "will not last a restart" in err
    assert board.get("PRI_MIXER_2_1") == off  # set and verified in RAM, but not written
    assert board.stored_value("PRIMARY_MIXER") == 255
    assert "not written to flash" in err
    assert cli.main(["board", "push", str(QUAD_X), "--udp", udp(board), "--write"]) == 0
    board.reboot()
    capsys.readouterr()
    assert cli.main(["board", "diff", str(path), "--udp", udp(board)]) == 1
    out = capsys.readouterr().out
    assert "changes 1 parameter:" in out
    assert "PRI_MIXER_2_1" in out.splitlines()[2]


def test_canned_secondary_is_inverted_at_boot_and_compared_within_the_tolerance(
    tmp_path: Path,
) -> None:
    with BoardEmulator(arithmetic="h7") as emu:
        file = load_params(exact_quad_x(tmp_path)).updated({"SECONDARY_MIXER": 4})
        hex_x = canned_mixer(4, as_secondary=True).matrix
        file = file.updated(
            {f"SEC_MIXER_{r}_{c}": f32(float(hex_x[r, c])) for r in range(10) for c in range(10)}
        )
        report = push_params(connect(emu), file, write=True)
        assert report.ok, report.problems()
        emu.reboot()
        assert emu.get("SEC_MIXER_2_5") != file["SEC_MIXER_2_5"]  # its own bits
        link = connect(emu)
        again = push_params(link, file)
        assert again.ok and again.sets == 0, again.problems()
        selectors = {d.derivation.selector for d in again.derived}
        assert selectors == {"PRIMARY_MIXER", "SECONDARY_MIXER"}


@pytest.mark.parametrize("example", ["exact", "repository"])
def test_on_the_firmwares_own_matrices_a_reboot_changes_nothing(
    example: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The board applies the matrices the real firmware holds (its x86-64 build's printout)."""
    path = str(exact_quad_x(tmp_path) if example == "exact" else QUAD_X)
    with BoardEmulator(arithmetic="firmware") as emu:
        assert cli.main(["board", "push", path, "--udp", udp(emu), "--write"]) == 0
        emu.reboot()
        capsys.readouterr()
        assert cli.main(["board", "diff", path, "--udp", udp(emu), "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["same"] and data["changes"] == []
        for d in data["derived_by_board"]:  # whatever differs from the file is within 1e-6
            assert abs(d["board"] - d["file"]) <= TOLERANCE
