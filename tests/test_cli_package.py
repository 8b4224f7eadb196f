"""The CLI package: its registry of subcommand modules, and what ``flightmix --help`` imports."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import flightmix.cli
from flightmix.firmware._canned import canned_mixer
from flightmix.firmware._mixer import Mixer

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numba", "matplotlib", "numpy", "yaml", "flightmix.check", "flightmix.design")


def _imported_after(argv: list[str]) -> list[str]:
    code = (
        "import sys, json\n"
        "from flightmix.cli import main\n"
        "try:\n"
        f"    main({argv!r})\n"
        "except SystemExit:\n"
        "    pass\n"
        f"print(json.dumps([m for m in {list(HEAVY)!r} if m in sys.modules]))\n"
    )
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]),
    }
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=False
    )
    assert result.returncode == 0, result.stderr
    loaded: list[str] = json.loads(result.stdout.strip().splitlines()[-1])
    return loaded


@pytest.mark.parametrize("argv", [["--help"], ["mix", "--help"], ["check", "--help"]])
def test_help_imports_no_library(argv: list[str]) -> None:
    assert _imported_after(argv) == []


def test_show_canned_does_not_import_numba_or_the_tools() -> None:
    assert _imported_after(["show", "quad_x"]) == ["numpy"]


def test_every_registered_module_adds_a_parser_with_run() -> None:
    """The registry contract other subcommands plug into: a module name with add_parser."""
    assert len(set(flightmix.cli.PLUGIN_MODULES)) == len(flightmix.cli.PLUGIN_MODULES)
    names = []
    for name in flightmix.cli.PLUGIN_MODULES:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(name).add_parser(sub)
        (command,) = sub.choices
        assert callable(sub.choices[command].get_default("run")), name
        names.append(command)
    assert names[:6] == ["show", "params", "mix", "design", "check", "plot"]


def test_json_forms_live_on_the_types() -> None:
    table = canned_mixer("hex_x")
    data = table.to_json()
    assert list(data) == ["name", "id", "output_types", "pwm_rate_hz", "matrix", "effectiveness"]
    assert data["matrix"] == [[float(x) for x in row] for row in table.matrix]
    out = Mixer({"PRIMARY_MIXER": 4}).mix([0, 0, -0.4, 0.1, 0, 0])
    js = out.to_json()
    assert [o["pwm_us"] for o in js["outputs"]] == [int(p) for p in out.pwm_us]
    assert json.loads(json.dumps(js, allow_nan=False)) == js
