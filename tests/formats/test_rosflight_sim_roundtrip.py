"""rosflight_sim's shipped multirotor file converted to a flightmix airframe file and back keeps
every term the simulator reads (issue 25): the induced drag, the ground effect, the coefficient
clamp and gravity included.

The file is ``tests/data/rosflight_sim_multirotor_dynamics.yaml`` (rosflight_ros_pkgs 68729f2);
its values are read from it, never typed in.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from flightmix.cli import main
from flightmix.errors import FormatError
from flightmix.formats import _rosflight_sim as rs
from flightmix.formats._convert import convert_text, read_as
from flightmix.formats._flightmix_file import load_airframe
from flightmix.model._constants import GRAVITY
from flightmix.sim._vehicle import kernel_params, sim_vehicle

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "rosflight_sim_multirotor_dynamics.yaml"
#: Declared by rosflight_sim but not used by it: no node reads them back.
UNUSED = {"rotor_positions"}


def _flat(text: str) -> dict[str, Any]:
    """The parameters of a ROS 2 parameter file, node blocks merged (YAML 1.1 reads ``.25``
    as a float; this file has no signed leading-dot numbers)."""
    out: dict[str, Any] = {}
    for block in yaml.safe_load(text).values():
        out.update(block["ros__parameters"])
    return out


def _close(a: Any, b: Any) -> bool:
    if isinstance(a, list):
        return len(a) == len(b) and all(_close(x, y) for x, y in zip(a, b, strict=True))
    return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=1e-15)


@pytest.fixture(scope="module")
def round_trip() -> tuple[dict[str, Any], dict[str, Any], str]:
    original = DATA.read_text()
    as_flightmix = convert_text(original, str(DATA), to="flightmix")
    back = convert_text(as_flightmix.text, "af.yaml", to="rosflight-sim", from_="flightmix")
    return _flat(original), _flat(back.text), as_flightmix.text


def test_every_parameter_survives_the_round_trip(
    round_trip: tuple[dict[str, Any], dict[str, Any], str],
) -> None:
    before, after, _ = round_trip
    for key, value in before.items():
        if key in UNUSED:
            assert key not in after
            continue
        if key in ("CD", "A_c"):
            continue  # one body-drag term: C_D A (below)
        assert key in after, key
        assert _close(after[key], value), (key, after[key], value)
    assert _close(after["CD"] * after["A_c"], before["CD"] * before["A_c"])
    # gravity is now stated: rosflight_sim's own default, in /** where dynamics and sensors see it
    assert after["gravity"] == rs.ROSFLIGHT_SIM_GRAVITY


def test_the_flightmix_file_holds_the_terms(
    round_trip: tuple[dict[str, Any], dict[str, Any], str], tmp_path: Path
) -> None:
    before, _, text = round_trip
    path = tmp_path / "rs.yaml"
    path.write_text(text)
    af = load_airframe(path).checked()
    assert af.induced_drag_s_per_m == before["CD_induced"]
    assert af.ground_effect_n == tuple(before["ground_effect"])
    assert af.propeller_coefficient_floor == rs.SIM_COEFFICIENT_FLOOR
    assert af.gravity_m_s2 == rs.ROSFLIGHT_SIM_GRAVITY
    assert not af.warnings


def test_nothing_the_simulator_reads_is_reported_lost() -> None:
    _, read = read_as(DATA.read_text(), str(DATA))
    assert not any("CD_induced" in x or "ground_effect" in x for x in read.lost), read.lost
    as_flightmix = convert_text(DATA.read_text(), str(DATA), to="flightmix")
    back = convert_text(as_flightmix.text, "af.yaml", to="rosflight-sim", from_="flightmix")
    # only what the simulator has no parameter for (PWM rates, rotor names)
    assert all("PWM rates" in x for x in back.lost), back.lost


def test_the_physics_is_the_same_after_the_round_trip(
    round_trip: tuple[dict[str, Any], dict[str, Any], str],
) -> None:
    """The simulated vehicle of the original file and of the file written back are equal,
    term by term (rotor table, parameter vector, inertia)."""
    original = sim_vehicle(read_as(DATA.read_text(), str(DATA))[1].airframe)
    as_flightmix = convert_text(DATA.read_text(), str(DATA), to="flightmix")
    text = convert_text(as_flightmix.text, "af.yaml", to="rosflight-sim", from_="flightmix").text
    again = sim_vehicle(read_as(text, "back.yaml", "rosflight-sim")[1].airframe)
    assert np.allclose(original.rotors, again.rotors, rtol=1e-12, atol=1e-15)
    assert np.allclose(kernel_params(original), kernel_params(again), rtol=1e-12, atol=1e-15)
    assert np.array_equal(original.inertia_kg_m2, again.inertia_kg_m2)


def test_a_flightmix_airframe_without_the_terms_writes_them_off() -> None:
    """An airframe with none of the terms gives rosflight_sim none, and its own gravity."""
    path = ROOT / "examples" / "airframes" / "quad_x.yaml"
    conv = convert_text(path.read_text(), str(path), to="rosflight-sim")
    p = _flat(conv.text)
    assert p["CD_induced"] == 0.0 and p["ground_effect"] == [0.0] * 5
    assert p["gravity"] == GRAVITY
    assert not any("induced" in w or "ground" in w for w in (*conv.warnings, *conv.lost))


def test_an_extrapolating_airframe_says_the_clamp_differs(tmp_path: Path) -> None:
    """Polynomials without rosflight_sim's floor: the file cannot say so; the writer tells."""
    text = convert_text(DATA.read_text(), str(DATA), to="flightmix").text
    text = text.replace("propeller_coefficient_floor: 0.0001", "propeller_coefficient_floor: 0.0")
    assert "propeller_coefficient_floor: 0.0\n" in text
    conv = convert_text(text, "af.yaml", to="rosflight-sim", from_="flightmix")
    assert any("propeller_coefficient_floor" in x and "extrapolates" in x for x in conv.lost)


def test_cli_round_trip(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mid, out = tmp_path / "rs.yaml", tmp_path / "back.yaml"
    assert main(["convert", str(DATA), "-o", str(mid), "--to", "flightmix"]) == 0
    assert main(["convert", str(mid), "-o", str(out), "--to", "rosflight-sim"]) == 0
    after = _flat(out.read_text())
    before = _flat(DATA.read_text())
    for key in ("CD_induced", "ground_effect", "CT_1", "CT_2", "CQ_1", "CQ_2"):
        assert _close(after[key], before[key]), key
    capsys.readouterr()
    # the output exists: not overwritten without --force (exit 2, one line)
    assert main(["convert", str(mid), "-o", str(out), "--to", "rosflight-sim"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--force" in err[0]


def test_bad_ground_effect_in_a_rosflight_sim_file_is_one_line(tmp_path: Path) -> None:
    text = DATA.read_text().replace(
        "ground_effect: [ -55.3516, 181.8265, -203.9874, 85.3735, -7.6619 ]",
        "ground_effect: [ -55.3516, 181.8265, -203.9874 ]",
    )
    assert "-203.9874 ]" in text
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(FormatError) as err:
        read_as(text, str(path))
    assert "ground_effect: expected 5 numbers" in str(err.value)
    assert "\n" not in str(err.value)
