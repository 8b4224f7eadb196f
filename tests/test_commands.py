"""Batch command files: what reads, and the one-line errors for what does not."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flightmix import Mixer
from flightmix.errors import CommandFileError, FlightmixError
from flightmix.logs._commands import OUTPUT_COLUMNS, read_commands, write_outputs


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "commands.csv"
    path.write_text(text, encoding="utf-8")
    return path


def test_reads_columns_in_any_order_with_optional_ones(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        "\ufeffQz,Fz,Fx,Fy,Qx,Qy,u9,override,armed,battery\n"
        "0.1,-0.5,0,0,0,0,0.25,attitude,1,12.5\n"
        "\n"
        "0,-0.2,0,0,0.3,0,0,546,false,11\n",
    )
    log = read_commands(path)
    assert log.commands.shape == (2, 10) and log.commands.dtype == np.float32
    assert log.commands[0].tolist() == pytest.approx([0, 0, -0.5, 0, 0, 0.1, 0, 0, 0, 0.25])
    assert log.override is not None and log.override.tolist() == [1, 546]
    assert log.armed is not None and log.armed.tolist() == [True, False]
    assert log.battery is not None and log.battery.tolist() == pytest.approx([12.5, 11.0])


def test_without_optional_columns_they_are_none(tmp_path: Path) -> None:
    log = read_commands(_write(tmp_path, "Fx,Fy,Fz,Qx,Qy,Qz\n0,0,-1,0,0,0\n"))
    assert log.override is None and log.armed is None and log.battery is None
    assert log.commands[0, 6:].tolist() == [0, 0, 0, 0]


def test_header_only_gives_no_commands(tmp_path: Path) -> None:
    log = read_commands(_write(tmp_path, "Fx,Fy,Fz,Qx,Qy,Qz\n"))
    assert log.commands.shape == (0, 10)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("", "empty file"),
        ("Fx,Fy,Fz,Qx,Qy\n", ":1: missing column(s) Qz"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,Rx\n", ":1: unknown column 'Rx'"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,Fz\n", ":1: column 'Fz' appears twice"),
        ("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,0,0,0\n", ":2: expected 6 values"),
        ("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,0,0,0,0\n0,0,abc,0,0,0\n", ":3: Fz: expected a number, got 'abc'"),
        ("Fx,Fy,Fz,Qx,Qy,Qz\n0,0,0,0,0,inf\n", ":2: Qz: expected a finite number"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,override\n0,0,0,0,0,0,sideways\n", ":2: override"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,override\n0,0,0,0,0,0,2048\n", ":2: override"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,armed\n0,0,0,0,0,0,maybe\n", ":2: armed"),
        ("Fx,Fy,Fz,Qx,Qy,Qz,battery\n0,0,0,0,0,0,nan\n", ":2: battery: expected a finite"),
    ],
)
def test_bad_files_name_file_line_and_column(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(CommandFileError) as info:
        read_commands(path)
    assert str(path) in str(info.value)
    assert message in str(info.value)
    assert "\n" not in str(info.value)
    assert isinstance(info.value, FlightmixError)


def test_missing_file_is_a_flightmix_error(tmp_path: Path) -> None:
    with pytest.raises(CommandFileError, match="cannot read"):
        read_commands(tmp_path / "nope.csv")


def test_outputs_round_trip_exactly(tmp_path: Path) -> None:
    rng = np.random.default_rng(7)
    commands = rng.uniform(-1, 1, (500, 10)).astype(np.float32)
    batch = Mixer({"PRIMARY_MIXER": 4}).mix_batch(commands)
    out = tmp_path / "out.csv"
    progress: list[tuple[int, int]] = []
    write_outputs(out, batch, progress=lambda done, total: progress.append((done, total)))
    lines = out.read_text().splitlines()
    assert lines[0].split(",") == list(OUTPUT_COLUMNS)
    values = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    assert np.array_equal(values[:, :14].astype(np.float32), batch.raw)
    assert np.array_equal(values[:, 14:].astype(np.int32), batch.pwm_us)
    assert progress[-1] == (500, 500)
