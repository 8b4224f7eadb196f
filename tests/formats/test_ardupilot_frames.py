"""``convert --to ardupilot`` writes, beside the Lua matrix, the ``.parm`` a Mission Planner
user loads: FRAME_CLASS/FRAME_TYPE and the SERVOn_FUNCTION motor mapping of a built-in frame,
or the scripting-matrix selection when the airframe is not one (and says which)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from flightmix.cli import main
from flightmix.design import Airframe
from flightmix.errors import FormatError
from flightmix.formats._convert import convert_file, convert_text, read_as
from flightmix.formats._factors import mixer_factors
from flightmix.formats._flightmix_file import loads_airframe

ROOT = Path(__file__).resolve().parents[2]
AIRFRAMES = ROOT / "examples" / "airframes"
#: Example airframes of upright lift rotors only, and the built-in frame each is.
BUILTIN = {
    "quad_x": "QUAD/X",
    "quad_plus": "QUAD/PLUSREV",
    "hex_x": "HEXA/X",
    "octo_x": "OCTA/DJI_X",
    "x8": "OCTAQUAD/X",
    "y6": "Y6/Y6B",
    "roscopter_multirotor_frame_config": "QUAD/X",
}


def _load(name: str) -> Airframe:
    path = AIRFRAMES / f"{name}.yaml"
    return loads_airframe(path.read_text(), str(path), default_name=name).checked()


def _flown(af: Airframe) -> dict[int, np.ndarray]:
    """What ArduPilot flies per output: the factors with each axis scaled to a largest of 1
    (ArduPilot's normalise_rpy_factors)."""
    rotors, f = mixer_factors(af, [], "ArduPilot")
    f = f / np.abs(f).max(axis=0)
    return {r.output: row for r, row in zip(rotors, f, strict=True)}


def _convert(af: Airframe, tmp_path: Path) -> tuple[str, str, tuple[str, ...]]:
    """The airframe as flightmix file -> ArduPilot: (Lua text, .parm text, notes)."""
    from flightmix.formats import _flightmix_file as flightmix_file

    src = tmp_path / f"{af.name}.yaml"
    src.write_text(flightmix_file.write(af, {}).text)
    dst = tmp_path / f"{af.name}.lua"
    conversion = convert_file(src, dst, force=True)
    return dst.read_text(), (tmp_path / f"{af.name}.parm").read_text(), conversion.notes


def _same_flight(a: Airframe, b: Airframe) -> None:
    fa, fb = _flown(a), _flown(b)
    assert sorted(fa) == sorted(fb)
    for out, row in fa.items():
        assert np.abs(fb[out] - row).max() <= 1e-3, out


@pytest.mark.parametrize("name", list(BUILTIN))
def test_builtin_frame_parm_flies_as_the_airframe(name: str, tmp_path: Path) -> None:
    af = _load(name)
    _, parm, notes = _convert(af, tmp_path)
    label = BUILTIN[name]
    assert f"built-in frame {label}" in notes[0] and "Lua matrix is not needed" in notes[0]
    assert "FRAME_CLASS,15" not in parm and "SCR_ENABLE" not in parm
    # Mission Planner's NAME,VALUE file, read back through flightmix's ArduPilot reader
    fmt, back = read_as(parm, "frame.parm")
    assert fmt == "ardupilot" and f"built-in frame {label}" in back.lost[0]
    _same_flight(af, back.airframe)


def test_motor_mapping_follows_the_outputs(tmp_path: Path) -> None:
    """The same quad X on other outputs: SERVOn_FUNCTION moves with the rotors."""
    af = _load("quad_x")
    moved = replace(af, rotors=tuple(replace(r, output=7 - r.output) for r in af.rotors))
    _, parm, _ = _convert(moved, tmp_path)
    servos = {ln.split(",")[0] for ln in parm.splitlines() if ln.startswith("SERVO")}
    assert servos == {"SERVO5_FUNCTION", "SERVO6_FUNCTION", "SERVO7_FUNCTION", "SERVO8_FUNCTION"}
    _same_flight(moved, read_as(parm, "moved.parm")[1].airframe)


def test_reversed_spins_are_another_frame(tmp_path: Path) -> None:
    """Spins count: quad X with every spin reversed is ArduPilot's QUAD/H, not QUAD/X."""
    af = _load("quad_x")
    flipped = replace(
        af, rotors=tuple(replace(r, spin="CW" if r.spin == "CCW" else "CCW") for r in af.rotors)
    )
    _, parm, notes = _convert(flipped, tmp_path)
    assert "QUAD/H" in notes[0] and "FRAME_TYPE,3" in parm
    _same_flight(flipped, read_as(parm, "h.parm")[1].airframe)


@pytest.mark.parametrize("case", ["tilted", "moved arm"])
def test_not_a_builtin_frame_says_so(case: str, tmp_path: Path) -> None:
    if case == "tilted":
        af = _load("hex_tilted")
        why = "not every rotor is an upright lift rotor"
    else:  # one arm of the quad X 40 % longer: no built-in frame flies it
        af = _load("quad_x")
        r0 = af.rotors[0]
        x, y, z = r0.position_m
        af = replace(af, rotors=(replace(r0, position_m=(1.4 * x, 1.4 * y, z)), *af.rotors[1:]))
        why = "mixing factors are not those of any built-in frame"
    lua, parm, notes = _convert(af, tmp_path)
    assert notes[0].startswith("not an ArduPilot built-in frame") and why in notes[0]
    assert "Lua scripting matrix is what ArduPilot needs" in notes[0]
    assert "FRAME_CLASS,15" in parm and "SCR_ENABLE,1" in parm
    # the .parm maps Lua motor_num i (ROSflight output i) to SERVO<i+1>
    for r in af.rotors:
        if r.axis[2] <= -0.5:
            assert f"SERVO{r.output + 1}_FUNCTION,{33 + r.output}" in parm
            assert f"add_motor_raw({r.output}," in lua
    with pytest.raises(FormatError, match="FRAME_CLASS: 15 is a scripting matrix"):
        read_as(parm, "matrix.parm")


def test_existing_parm_needs_force_and_nothing_is_written(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src, dst, parm = AIRFRAMES / "quad_x.yaml", tmp_path / "q.lua", tmp_path / "q.parm"
    parm.write_text("mine\n")
    assert main(["convert", str(src), "-o", str(dst)]) == 2
    assert "q.parm: exists" in capsys.readouterr().err
    assert not dst.exists() and parm.read_text() == "mine\n"
    assert main(["convert", str(src), "-o", str(dst), "--force", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["companion"] == str(parm) and "QUAD/X" in report["notes"][0]
    assert parm.read_text().startswith("# ArduPilot parameters")


def test_convert_text_carries_the_parm() -> None:
    path = AIRFRAMES / "hex_x.yaml"
    conversion = convert_text(path.read_text(), str(path), to="ardupilot")
    assert conversion.companion is not None and conversion.companion[0] == ".parm"
    assert "FRAME_CLASS,2\nFRAME_TYPE,1\n" in conversion.companion[1]
