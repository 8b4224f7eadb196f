"""Airframe lengths a small aircraft cannot have (issue 20, item 7): a rotor more than 10 m from
the CG or a propeller above 3 m is refused at the field the file gives (millimetres typed as
metres), one above 3 m / 1 m is accepted with a warning; the examples say nothing."""

from __future__ import annotations

from pathlib import Path

import pytest

from flightmix.cli import main
from flightmix.errors import AirframeError
from flightmix.formats._flightmix_file import load_airframe, loads_airframe

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples" / "airframes"
QUAD = (EXAMPLES / "quad_x.yaml").read_text(encoding="utf-8")
ROSCOPTER = (EXAMPLES / "roscopter_multirotor_frame_config.yaml").read_text(encoding="utf-8")


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize(
    ("old", "new", "field", "says"),
    [
        ("arm_m: 0.225, angle_deg: 45", "arm_m: 225, angle_deg: 45", "rotors[0].arm_m",
         "did you give millimetres (0.225 m)"),
        ("arm_m: 0.225, angle_deg: 45", "arm_m: 22.5, angle_deg: 45", "rotors[0].arm_m",
         "centimetres (0.225 m)"),
        ("diameter_in: 10", "diameter_m: 254", "propeller.diameter_m",
         "did you give millimetres (0.254 m)"),
        ("diameter_in: 10", "diameter_in: 254", "propeller.diameter_in",
         "254 in (6.45 m)"),
        ("diameter_in: 10", "diameter_m: 10", "propeller.diameter_m", "inches (0.254 m)"),
        ("{output: 1, arm_m: 0.225, angle_deg: 135, spin: CW}",
         "{output: 1, position_m: [-159, 159, 0], spin: CW}", "rotors[1].position_m",
         "millimetres (0.225 m)"),
    ],
)  # fmt: skip
def test_unit_slips_are_refused_at_the_field_typed(
    old: str, new: str, field: str, says: str
) -> None:
    text = QUAD.replace(old, new, 1)
    assert text != QUAD
    with pytest.raises(AirframeError) as err:
        loads_airframe(text, "quad.yaml").checked()
    message = str(err.value)
    assert message.startswith(f"quad.yaml:{_line_of(text, new.split(',')[0])}: {field}: ")
    assert says in message and "\n" not in message


def test_roscopter_positions_in_millimetres_name_motor_positions() -> None:
    text = ROSCOPTER.replace("0.2298", "229.8")
    with pytest.raises(AirframeError, match=r"motor_positions\[0\]: .*millimetres"):
        loads_airframe(text, "frame.yaml").checked()


def test_design_refuses_before_it_says_cannot_hover(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / "quad.yaml"
    path.write_text(QUAD.replace("diameter_in: 10", "diameter_m: 254"), encoding="utf-8")
    assert main(["design", str(path), "-o", str(tmp_path / "out.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "propeller.diameter_m" in err
    assert "hover" not in err and not (tmp_path / "out.yaml").exists()


@pytest.mark.parametrize(
    ("old", "new", "field"),
    [
        ("arm_m: 0.225, angle_deg: 45", "arm_m: 4, angle_deg: 45", "rotors[0].arm_m"),
        ("diameter_in: 10", "diameter_m: 1.5", "propeller.diameter_m"),
    ],
)
def test_large_but_possible_lengths_are_warned(old: str, new: str, field: str) -> None:
    text = QUAD.replace(old, new, 1)
    af = loads_airframe(text, "quad.yaml").checked()
    found = [w for w in af.warnings if f": {field}: " in w]
    assert len(found) == 1 and "large for a small aircraft" in found[0]
    assert found[0].startswith(f"quad.yaml:{_line_of(text, new.split(',')[0])}: ")


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.yaml")), ids=lambda p: p.stem)
def test_the_examples_are_plausible(path: Path) -> None:
    af = load_airframe(path).checked()
    assert not [w for w in af.warnings if "small aircraft" in w]
