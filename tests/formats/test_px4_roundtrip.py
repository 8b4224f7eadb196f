"""PX4 round trip keeps the vehicle: flightmix -> PX4 -> flightmix designs the same mixer.

PX4 holds per rotor the thrust at full command (CA_ROTORn_CT, N) and torque/thrust (KM, m); the
reader chooses the motor and propeller so that both are kept, and says what it invented.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from flightmix import design_mixer
from flightmix.cli import main
from flightmix.design import Airframe
from flightmix.formats import _px4 as px4
from flightmix.formats._convert import convert_text, read_as
from flightmix.formats._flightmix_file import loads_airframe

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = sorted((ROOT / "examples" / "airframes").glob("*.yaml"))
NAMES = [p.stem for p in EXAMPLES]
TOLERANCE = 1e-4


def _load(path: Path) -> Airframe:
    return loads_airframe(path.read_text(), str(path), default_name=path.stem).checked()


def _through_px4(path: Path, edit: object = None) -> tuple[Airframe, tuple[str, ...], str]:
    """The example as flightmix -> PX4 (-> edited) -> flightmix YAML -> airframe file read
    (the path of ``flightmix design``), the lost lines and the PX4 text."""
    there = convert_text(path.read_text(), str(path), to="px4")
    text = there.text if edit is None else edit(there.text)  # type: ignore[operator]
    back = convert_text(text, "vehicle.params", to="flightmix")
    return loads_airframe(back.text, "back.yaml").checked(), back.lost, text


def _strip_comment(text: str) -> str:
    """The file as QGroundControl saves it after loading it: no comment lines."""
    return "".join(ln + "\n" for ln in text.splitlines() if not ln.startswith("#"))


def _values(text: str) -> dict[str, float]:
    rows = [ln.split() for ln in text.splitlines() if ln and not ln.startswith("#")]
    return {r[2]: float(r[3]) for r in rows}


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(a)))


@pytest.mark.parametrize("path", EXAMPLES, ids=NAMES)
def test_px4_round_trip_designs_the_same_mixer(path: Path) -> None:
    original = _load(path)
    back, lost, _ = _through_px4(path)
    assert back.mass_kg == pytest.approx(original.mass_kg)
    assert back.battery_max_v == pytest.approx(original.battery_max_v)
    for normalised in (False, True):
        d0 = design_mixer(original, normalised=normalised)
        d1 = design_mixer(back, normalised=normalised)
        assert d1.table.output_types == d0.table.output_types
        assert _relative(d0.table.matrix, d1.table.matrix) <= TOLERANCE, normalised
    assert any("flightmix's comment line" in item for item in lost)


@pytest.mark.parametrize("path", EXAMPLES, ids=NAMES)
def test_without_flightmix_comment_every_rotor_keeps_ct_and_km(path: Path) -> None:
    """A file QGroundControl saved (no comments): CT and KM come back, the rest is invented and
    said to be."""
    original = _load(path)
    back, lost, text = _through_px4(path, _strip_comment)
    again = _values(px4.write(back, {}).text)
    first = _values(text)
    for name, value in first.items():
        if name.startswith("CA_ROTOR") and name.endswith(("_CT", "_KM")):
            assert again[name] == pytest.approx(value, rel=1e-6), name
    shown = " ".join(lost)
    assert "invented 25 V" in shown and "--battery-v" in shown
    assert "--mass-kg" in shown and "C_T and C_Q chosen" in shown
    if not original.surfaces:  # the throttle-fraction mixer is the vehicle's
        d0 = design_mixer(original, normalised=True)
        d1 = design_mixer(back, normalised=True)
        assert _relative(d0.table.matrix, d1.table.matrix) <= TOLERANCE
    else:  # surface units are PX4 scalings: said, not hidden
        assert "read as N m per unit" in shown


def test_without_comment_the_physical_mixer_is_not_claimed() -> None:
    """Invented figures change the Omega^2 scale of the physical mixer: the report says so."""
    path = ROOT / "examples" / "airframes" / "quad_x.yaml"
    back, lost, _ = _through_px4(path, _strip_comment)
    d0, d1 = design_mixer(_load(path)), design_mixer(back)
    assert _relative(d0.table.matrix, d1.table.matrix) > 0.01
    assert any("physical mixer's Omega^2 scale follows from the invented" in x for x in lost)


def test_edited_ct_is_kept_and_the_stale_comment_ignored() -> None:
    path = ROOT / "examples" / "airframes" / "quad_x.yaml"
    ct = _values(convert_text(path.read_text(), str(path), to="px4").text)["CA_ROTOR0_CT"]

    def edit(text: str) -> str:
        lines = []
        for ln in text.splitlines():
            parts = ln.split("\t")
            if len(parts) == 5 and parts[2].endswith("_CT"):
                parts[3] = repr(2.0 * ct)
            lines.append("\t".join(parts))
        return "\n".join(lines) + "\n"

    back, lost, _ = _through_px4(path, edit)
    assert any("comment does not give the file's CA_ROTORn_CT/KM" in x for x in lost)
    again = _values(px4.write(back, {}).text)
    assert again["CA_ROTOR0_CT"] == pytest.approx(2.0 * ct, rel=1e-6)


def test_mass_and_battery_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = ROOT / "examples" / "airframes" / "hex_x.yaml"
    params = tmp_path / "hex.params"
    assert main(["convert", str(src), "-o", str(params)]) == 0
    bare = tmp_path / "bare.params"
    bare.write_text(_strip_comment(params.read_text()))
    out = tmp_path / "hex.yaml"
    options = ["--to", "flightmix", "--mass-kg", "2.6", "--battery-v", "16.8"]
    code = main(["convert", str(bare), "-o", str(out), *options])
    assert code == 0
    printed = capsys.readouterr().out
    assert "invented 25 V" not in printed and "mass: PX4 does not hold it" not in printed
    back = loads_airframe(out.read_text(), str(out)).checked()
    assert back.mass_kg == 2.6 and back.battery_max_v == 16.8
    first, again = _values(bare.read_text()), _values(px4.write(back, {}).text)
    assert again["CA_ROTOR3_CT"] == pytest.approx(first["CA_ROTOR3_CT"], rel=1e-6)
    # the comment's battery differs from --battery-v: its figures no longer give CT
    _, read = read_as(params.read_text(), str(params), battery_v=12.0)
    assert any("--battery-v differs" in x for x in read.lost)
    bad = ["convert", str(bare), "-o", str(tmp_path / "x.yaml"), "--to", "flightmix"]
    assert main([*bad, "--mass-kg", "-1"]) == 2
    assert "--mass-kg: expected a number above 0" in capsys.readouterr().err


def test_foreign_file_rotors_of_different_ct_each_keep_theirs() -> None:
    """A PX4 file flightmix did not write: rotors of 8 N and 2000 N at full command (the
    default motor cannot give the latter: its resistance is lowered, and that is said)."""
    rows: list[tuple[str, float, int]] = [("CA_ROTOR_COUNT", 4, 6)]
    for i, (x, y, km, ct) in enumerate(
        [(0.2, 0.2, 0.05, 8.0), (-0.2, -0.2, 0.05, 8.0), (0.2, -0.2, -0.05, 2000.0),
         (-0.2, 0.2, -0.03, 8.0)]
    ):  # fmt: skip
        rows += [(f"CA_ROTOR{i}_PX", x, 9), (f"CA_ROTOR{i}_PY", y, 9)]
        rows += [(f"CA_ROTOR{i}_KM", km, 9), (f"CA_ROTOR{i}_CT", ct, 9)]
    text = "".join(f"1\t1\t{n}\t{v}\t{k}\n" for n, v, k in rows)
    _, read = read_as(text, "foreign.params")
    af = read.airframe.checked()
    assert all(r.propeller is not None for r in af.rotors)
    again = _values(px4.write(af, {}).text)
    for name, value, _ in rows[1:]:
        assert again[name] == pytest.approx(value, rel=1e-6), name
    shown = " ".join(read.lost)
    assert "R lowered" in shown and "one propeller per rotor" in shown
