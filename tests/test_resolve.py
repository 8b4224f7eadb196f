"""The input resolver (issue 23): a name or file becomes a typed ``VehicleSource`` below the
shells; ``plot`` adds its top view and ``authority`` analyses it."""

from __future__ import annotations

import inspect
import os
import subprocess
import sys
from pathlib import Path

from flightmix.analysis._allocation import vehicle_of_source
from flightmix.analysis._source import VehicleSource
from flightmix.plot._source import load_source as plot_source
from flightmix.resolve import load_source

ROOT = Path(__file__).resolve().parents[1]
AIRFRAMES = ROOT / "examples" / "airframes"


def test_the_resolver_gives_a_vehicle_source() -> None:
    canned = load_source("quad_x")
    assert isinstance(canned, VehicleSource) and canned.kind == "canned"
    assert canned.canned_id == 2 and canned.mixer is not None and canned.vehicle is not None
    frame = load_source(str(AIRFRAMES / "hex_x.yaml"))
    assert frame.kind == "airframe" and frame.airframe is not None
    assert frame.hover is not None and frame.hover < 0.0  # Fz = -m g
    assert vehicle_of_source(frame).mass_kg == frame.airframe.mass_kg


def test_the_picture_source_is_the_resolved_vehicle_with_a_top_view() -> None:
    drawn = plot_source(str(AIRFRAMES / "hex_x.yaml"))
    assert drawn.source.kind == "airframe" and len(drawn.layout.rotors) == 6
    assert drawn.mixer is drawn.source.mixer and drawn.vehicle is drawn.source.vehicle


def test_the_analysis_takes_a_typed_source() -> None:
    hint = inspect.signature(vehicle_of_source).parameters["src"].annotation
    assert hint in ("VehicleSource", VehicleSource)


def test_resolving_a_canned_mixer_loads_neither_plot_nor_design() -> None:
    code = (
        "import sys; from flightmix.resolve import load_source; load_source('hex_x')\n"
        "print(sorted(m for m in ('flightmix.plot', 'flightmix.design', 'flightmix.cli')"
        " if m in sys.modules))\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    }
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, env=env, check=True).stdout  # fmt: skip
    assert out.strip() == "[]"
