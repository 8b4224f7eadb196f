"""``design``, ``authority`` and ``plot --authority`` report the same torque authority for the
same vehicle: one computation, :func:`flightmix.analysis.authority`, and one result,
:class:`flightmix.analysis.Authority` (issue 23; analysis._authority's module docstring)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from flightmix import jit
from flightmix.analysis import Authority, authority
from flightmix.cli import main
from flightmix.design import design_mixer
from flightmix.formats import load_airframe
from flightmix.plot._source import load_source

AIRFRAMES = Path(__file__).resolve().parents[2] / "examples" / "airframes"
MULTIROTORS = ["quad_x", "quad_plus", "hex_x", "hex_tilted", "y6", "x8", "octo_x",
               "roscopter_multirotor_frame_config", "quadplane"]  # fmt: skip
#: ``flightmix authority`` studies multirotors whose every motor lifts: not the quadplane.
NOT_LIFTING = {"quadplane"}
#: The design's vehicle is the checked airframe, the plot's the file's as read: the same
#: numbers up to float rounding.
SAME = 1e-9


def json_of(capsys: pytest.CaptureFixture[str], *argv: str) -> dict[str, object]:
    main(list(argv))
    data: dict[str, object] = json.loads(capsys.readouterr().out)
    return data


@pytest.mark.parametrize("name", MULTIROTORS)
def test_every_command_reports_the_one_result(
    name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    path = str(AIRFRAMES / f"{name}.yaml")
    design = design_mixer(load_airframe(path))
    assert isinstance(design.authority, Authority)
    one = design.authority.axis_limits
    # design: its figures are the result's limits (physical form: N m, signed)
    assert design.authority_nm == pytest.approx(one * np.array([-1.0, 1.0]), rel=0, abs=0)
    axes = json_of(capsys, "design", path, "--json")["torque_authority"]["axes"]  # type: ignore[index]
    # authority: the firmware strategy's figures
    limits = None
    if name not in NOT_LIFTING:
        report = json_of(capsys, "authority", path, "--json", "--strategy", "firmware")
        limits = report["authority"]["axis_limits"]  # type: ignore[index]
    # plot --authority: the picture's result
    plot = load_source(path).authority(directions=4)
    assert isinstance(plot, Authority)
    for k, axis in enumerate(("Qx", "Qy", "Qz")):
        figures = [-one[k, 0], one[k, 1]]
        assert [axes[axis]["negative_nm"], axes[axis]["positive_nm"]] == figures, axis
        assert limits is None or limits[axis] == pytest.approx(figures, rel=SAME), axis
        assert [-plot.axis_limits[k, 0], plot.axis_limits[k, 1]] == pytest.approx(
            figures, rel=SAME
        ), axis
        assert plot.axis_limited_by[k] == design.authority.axis_limited_by[k], axis


def test_the_attainable_set_is_reported_apart_from_the_authority(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A hexacopter's pseudo-inverse mixer delivers less roll than the attainable set holds:
    ``authority`` prints both, each under its own name."""
    path = str(AIRFRAMES / "hex_x.yaml")
    report = json_of(capsys, "authority", path, "--json", "--strategy", "firmware")
    firmware = report["authority"]["axis_limits"]["Qx"][1]  # type: ignore[index]
    attainable = report["attainable"]["axis_limits"]["Qx"][1]  # type: ignore[index]
    assert firmware == pytest.approx(3.2417, rel=1e-3)
    assert attainable == pytest.approx(4.8625, rel=1e-3)
    main(["authority", path, "--strategy", "firmware"])
    text = capsys.readouterr().out
    assert "torque authority: what the firmware mixer delivers exactly" in text
    assert "the best allocation's reach" in text


def test_the_limiting_actuators_are_those_the_firmware_clamps() -> None:
    """hex X rolling: the side rotors (out 1 and 4, the largest roll arm) reach idle first."""
    src = load_source(str(AIRFRAMES / "hex_x.yaml"))
    assert src.mixer is not None and src.vehicle is not None
    a = authority(src.mixer, src.vehicle, hover=src.hover, directions=4)
    assert a.axis_limited_by[0] == (4, 1)
    # the axes alone (the design's): the same bits, each direction is bisected on its own
    axes = authority(src.mixer, src.vehicle, hover=src.hover, directions=0)
    assert axes.planes == () and axes.axis_limits.tobytes() == a.axis_limits.tobytes()
    text = design_mixer(load_airframe(AIRFRAMES / "hex_x.yaml")).report.text()
    assert "Qx  -3.242 .. +3.242 N m  (limited by rotor4 / rotor1)" in text


def test_python_while_cold_gives_the_compiled_figures() -> None:
    """The design's authority mixes as Python while numba is not loaded: the same bits."""
    src = load_source(str(AIRFRAMES / "y6.yaml"))
    assert src.mixer is not None and src.vehicle is not None
    python = authority(src.mixer, src.vehicle, hover=src.hover, directions=4,
                       python_while_cold=True)  # fmt: skip
    jit.load()
    compiled = authority(src.mixer, src.vehicle, hover=src.hover, directions=4)
    assert python.axis_limits.tobytes() == compiled.axis_limits.tobytes()
    assert python.axis_limited_by == compiled.axis_limited_by


@pytest.mark.skipif(not jit.HAVE_JIT, reason="numba is not in use")
def test_a_design_does_not_load_numba() -> None:
    code = (
        "import sys\n"
        "from flightmix.cli import main\n"
        f"code = main(['design', {str(AIRFRAMES / 'hex_x.yaml')!r}, '--json'])\n"
        "print(code, 'numba' in sys.modules, file=sys.stderr)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.splitlines()[-1] == "0 False"
