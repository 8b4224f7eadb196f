"""Betaflight built-in mixers (``mixer HEX6X`` with no ``mmix`` lines) read as those frames,
recognised without ``--from``; thrust fits that end at a format's limit say so."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.errors import FormatError
from flightmix.formats import _betaflight as betaflight
from flightmix.formats._convert import convert_text, detect, read_as

#: A ``diff all`` as Betaflight 4.4 prints it (its header lines, sections, a non-default mixer).
DIFF_ALL = """# diff all

# version
# Betaflight / STM32F7X2 (S7X2) 4.4.2 Jun  9 2023 / 12:34:56 (abcdef) MSP API: 1.45

# start the command batch
batch start

board_name MATEKF722

# feature
feature -AIRMODE

# mixer
mixer {mixer}

# master
set motor_pwm_protocol = DSHOT600

batch end
"""
#: Tables whose proportions an airframe holds exactly (the V/A-tails' unequal yaw factors need
#: one torque/thrust ratio per motor: signs kept, proportions not).
EXACT = [name for name in betaflight.BUILTIN if name not in ("VTAIL4", "ATAIL4")]


def _mmix(text: str) -> np.ndarray:
    rows = [ln.split()[2:] for ln in text.splitlines() if ln.startswith("mmix ")]
    return np.array([[float(v) for v in r] for r in rows if len(r) == 4])


def _scaled(table: tuple[tuple[float, float, float, float], ...]) -> np.ndarray:
    """Betaflight's table with flightmix's writer scaling (throttle, roll+pitch, yaw: max 1)."""
    t = np.array(table, dtype=np.float64)
    t[:, 0] /= np.abs(t[:, 0]).max()
    t[:, 1:3] /= np.abs(t[:, 1:3]).max()
    t[:, 3] /= np.abs(t[:, 3]).max()
    return t


@pytest.mark.parametrize("name", list(betaflight.BUILTIN))
def test_diff_all_with_a_builtin_mixer_is_that_frame(name: str) -> None:
    text = DIFF_ALL.format(mixer=name)
    assert detect(text, "bf.txt") == "betaflight"
    conversion = convert_text(text, "bf.txt", to="betaflight")
    table = betaflight.BUILTIN[name]
    assert len(conversion.airframe.rotors) == len(table)
    got, want = _mmix(conversion.text), _scaled(table)
    assert (np.sign(got) == np.sign(want)).all()
    if name in EXACT:
        assert np.abs(got - want).max() <= 2e-6
    lost = read_as(text, "bf.txt")[1].lost
    assert any(f"mixer {name}: read as Betaflight's built-in table" in x for x in lost)


def test_hex6x_spins_and_positions_follow_betaflights_table() -> None:
    af = read_as(DIFF_ALL.format(mixer="HEX6X"), "bf.txt")[1].airframe
    # motor 5 is RIGHT (y > 0 in NED) and CW (Betaflight yaw -1), motor 6 LEFT and CCW
    right, left = af.rotors[4], af.rotors[5]
    assert right.position_m[1] > 0.2 and abs(right.position_m[0]) < 1e-9 and right.spin == "CW"
    assert left.position_m[1] < -0.2 and left.spin == "CCW"
    # motor 1 is REAR_R: behind (x < 0), on the right, CCW (yaw +1)
    rear_r = af.rotors[0]
    assert rear_r.position_m[0] < 0 < rear_r.position_m[1] and rear_r.spin == "CCW"


def test_diff_all_without_a_mixer_line_is_the_default_quadx() -> None:
    text = "\n".join(ln for ln in DIFF_ALL.splitlines() if "mixer" not in ln) + "\n"
    fmt, read = read_as(text, "bf.txt")
    assert fmt == "betaflight" and len(read.airframe.rotors) == 4
    quadx = read_as("mixer QUADX\n", "q.txt")[1].airframe
    assert read.airframe.rotors == quadx.rotors
    assert any("no mixer line" in x and "QUADX" in x for x in read.lost)


def test_mmix_lines_under_a_builtin_mixer_are_ignored_as_betaflight_does() -> None:
    quad = "mmix reset\nmmix 0 1 -1 1 -1\nmmix 1 1 -1 -1 1\nmmix 2 1 1 1 1\nmmix 3 1 1 -1 -1\n"
    _, read = read_as(DIFF_ALL.format(mixer="HEX6X") + quad, "bf.txt")
    assert len(read.airframe.rotors) == 6
    assert any("mmix" in w and "ignored" in w for w in read.warnings)
    _, custom = read_as(DIFF_ALL.format(mixer="CUSTOM") + quad, "bf.txt")
    assert len(custom.airframe.rotors) == 4 and not custom.warnings


@pytest.mark.parametrize(
    ("mixer", "why"),
    [
        ("TRI", "steers with servos"),
        ("Y4", "spins cannot be told"),
        ("HEX6H", "spins cannot be told"),
        ("CUSTOM", "the file has none"),
    ],
)
def test_builtin_mixers_not_read_say_why(
    mixer: str, why: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "bf.txt"
    src.write_text(DIFF_ALL.format(mixer=mixer))
    with pytest.raises(FormatError, match=why):
        read_as(src.read_text(), str(src))
    assert main(["convert", str(src), "-o", str(tmp_path / "x.yaml"), "--to", "flightmix"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"bf.txt:15: mixer: {mixer} is not read" in err[0]


def test_text_that_is_not_betaflight_is_not_taken_for_it() -> None:
    assert not betaflight.looks_like("mixer: custom\nrotors: 4\n")
    assert not betaflight.looks_like("# a comment\nmixer SOMETHING\n")
    assert betaflight.looks_like("mixer hex6x\n")


def test_thrust_fit_at_the_format_limit_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["convert", "--thrust-curve", "px4:1", "--to", "betaflight"]) == 0
    out = capsys.readouterr().out
    assert "thrust_linear = 150" in out and "ends at the upper end" in out
    assert main(["convert", "--thrust-curve", "px4:1", "--to", "betaflight", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["at_limit"] == "upper end"
    # inside the range, and an exact fit on the range's end, say nothing of a limit
    for spec, to in (("px4:0.5", "betaflight"), ("px4:0", "px4")):
        assert main(["convert", "--thrust-curve", spec, "--to", to, "--json"]) == 0
        assert json.loads(capsys.readouterr().out)["at_limit"] is None
