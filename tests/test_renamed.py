"""The module paths before issue 23 still import, without a warning, and give the same objects as
the new places (flightmix._renamed)."""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import pytest

import flightmix
from flightmix import _renamed

#: Old path -> a name it held -> the public place of that name.
OLD = {
    "flightmix.commands": ("read_commands", "flightmix.logs._commands"),
    "flightmix.params.paramfile": ("dumps_params", "flightmix.params"),
    "flightmix.check.render": ("render_text", "flightmix.check"),
    "flightmix.plot.source": ("load_source", "flightmix.plot"),
    "flightmix.firmware.tables": ("OutputType", "flightmix.firmware"),
    "flightmix.firmware.mixer": ("Mixer", "flightmix.firmware"),
    "flightmix.firmware.schema": ("SCHEMA", "flightmix.params"),
    "flightmix.design.airframe_file": ("load_airframe", "flightmix.formats"),
}


@pytest.mark.parametrize("old", sorted(OLD))
def test_an_old_path_imports_quietly_with_the_same_objects(old: str) -> None:
    name, new = OLD[old]
    sys.modules.pop(old, None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a tool that fails on any warning still imports it
        module = importlib.import_module(old)
    assert getattr(module, name) is getattr(importlib.import_module(new), name)


def test_an_unknown_path_is_still_an_import_error() -> None:
    assert _renamed.new_path("flightmix.firmware.no_such_module") is None
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("flightmix.firmware.no_such_module")
    sys.modules.pop("flightmix.firmware.mixer", None)
    mixer = importlib.import_module("flightmix.firmware.mixer")
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        mixer.no_such_name  # noqa: B018


def test_the_real_modules_are_not_touched() -> None:
    real = importlib.import_module("flightmix.firmware._mixer")
    assert real.__name__ == "flightmix.firmware._mixer"
    assert real.__spec__ is not None and real.__spec__.name == "flightmix.firmware._mixer"
    assert flightmix.Mixer is real.Mixer


def test_the_new_code_imports_no_old_path() -> None:
    """flightmix itself never goes through the finder: a CLI run imports no old path."""
    code = (
        "import sys; from flightmix.cli import main; "
        "rc = main(['mix', '--params', 'examples/params/quad_x.yaml', '--u', '0,0,-0.5,0,0,0']); "
        "old = [m for m, mod in list(sys.modules.items()) "
        "if type(getattr(getattr(mod, '__spec__', None), 'loader', None)).__name__ "
        "== '_OldPathFinder']; print(old, file=sys.stderr); sys.exit(rc if not old else 3)"
    )
    done = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=str(_root()),
        timeout=120,
    )
    assert done.returncode == 0, done.stderr


def _root() -> object:
    from pathlib import Path

    return Path(__file__).resolve().parents[1]
