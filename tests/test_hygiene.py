"""Hygiene the suite enforces: the public surface is ``flightmix.__all__``, and the doctests of
every module run."""

from __future__ import annotations

import doctest
import importlib
import pkgutil
import types

import pytest

import flightmix

#: Every module of flightmix (plot.draw imports matplotlib only inside its functions).
MODULES = sorted(
    m.name
    for m in pkgutil.walk_packages(flightmix.__path__, "flightmix.")
    if "__main__" not in m.name
)


def test_all_is_the_public_surface() -> None:
    """Every name of ``__all__`` exists; every other module-level name is private (``_x``), a
    dunder, or a subpackage/module of flightmix."""
    assert sorted(flightmix.__all__) == sorted(set(flightmix.__all__))
    for name in flightmix.__all__:
        assert getattr(flightmix, name) is not None, name
    assert set(dir(flightmix)) >= set(flightmix.__all__)
    for name, value in vars(flightmix).items():
        if name in flightmix.__all__ or name.startswith("_"):
            continue
        assert isinstance(value, types.ModuleType), f"flightmix.{name} is public but not in __all__"
        assert value.__name__ == f"flightmix.{name}", name
    with pytest.raises(AttributeError):
        _ = flightmix.no_such_name  # type: ignore[attr-defined]


def test_every_module_is_found() -> None:
    assert {"flightmix.errors", "flightmix.cli._mix", "flightmix.plot._draw"} <= set(MODULES)


@pytest.mark.parametrize("module_name", MODULES)
def test_doctests(module_name: str) -> None:
    module = importlib.import_module(module_name)
    result = doctest.testmod(module, verbose=False, report=True, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0, f"{result.failed} of {result.attempted} doctests failed"
