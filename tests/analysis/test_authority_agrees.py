"""``design``, ``authority`` and ``plot --authority`` report the same torque authority for the
same vehicle (issue 23: one authority definition, analysis.authority's module docstring)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from flightmix.cli import main
from flightmix.plot._source import load_source

AIRFRAMES = Path(__file__).resolve().parents[2] / "examples" / "airframes"
MULTIROTORS = ["quad_x", "quad_plus", "hex_x", "hex_tilted", "y6", "x8", "octo_x",
               "roscopter_multirotor_frame_config"]  # fmt: skip
#: The firmware figures come from a bisection that is generous by a few 1e-5 (its tolerance).
RTOL = 1e-3


def json_of(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, object]:
    main(list(argv))
    data: dict[str, object] = json.loads(capsys.readouterr().out)
    return data


@pytest.mark.parametrize("name", MULTIROTORS)
def test_design_and_authority_report_the_same_figures(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = str(AIRFRAMES / f"{name}.yaml")
    design = json_of(capsys, "design", path, "--json")
    report = json_of(capsys, "authority", path, "--json", "--strategy", "firmware")
    axes = design["torque_authority"]["axes"]  # type: ignore[index]
    limits = report["authority"]["axis_limits"]  # type: ignore[index]
    plot = load_source(path).authority(directions=4).axis_limits
    for k, axis in enumerate(("Qx", "Qy", "Qz")):
        designed = [axes[axis]["negative_nm"], axes[axis]["positive_nm"]]
        assert limits[axis] == pytest.approx(designed, rel=RTOL), axis
        assert [-plot[k, 0], plot[k, 1]] == pytest.approx(designed, rel=RTOL), axis


def test_the_attainable_set_is_reported_apart_from_the_authority(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A hexacopter's pseudo-inverse mixer delivers less roll than the attainable set holds:
    ``authority`` prints both, each under its own name."""
    path = str(AIRFRAMES / "hex_x.yaml")
    report = json_of(capsys, "authority", path, "--json", "--strategy", "firmware")
    firmware = report["authority"]["axis_limits"]["Qx"][1]  # type: ignore[index]
    attainable = report["attainable"]["axis_limits"]["Qx"][1]  # type: ignore[index]
    assert firmware == pytest.approx(3.2417, rel=RTOL)
    assert attainable == pytest.approx(4.8625, rel=RTOL)
    main(["authority", path, "--strategy", "firmware"])
    text = capsys.readouterr().out
    assert "torque authority: what the firmware mixer delivers exactly" in text
    assert "the best allocation's reach" in text
