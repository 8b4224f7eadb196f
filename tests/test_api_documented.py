"""The documented API is exactly what is exported: docs/api.md against each ``__all__``.

docs/api.md has one ``## `flightmix.x``` heading per package (and per top-level module with an
``__all__``) and under it one ``- `NAME`: what it is`` line per public name. The names under a
heading must be exactly that module's ``__all__``, each of them must import, and every module
inside a package is private (``_name``): the package's ``__init__`` is its only public face.
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "flightmix"
API_PAGE = ROOT / "docs" / "api.md"

#: The packages of flightmix (each with its public names in ``__init__.__all__``).
PACKAGES = sorted(
    f"flightmix.{p.name}"
    for p in SRC.iterdir()
    if (p / "__init__.py").exists() and not p.name.startswith("_")
)
#: The top-level modules that declare an ``__all__`` (read without importing them).
TOP_MODULES = sorted(
    f"flightmix.{p.stem}"
    for p in SRC.glob("*.py")
    if not p.stem.startswith("_") and re.search(r"^__all__\b", p.read_text("utf-8"), re.M)
)
EXPORTING = ["flightmix", *PACKAGES, *TOP_MODULES]


def _documented() -> dict[str, list[str]]:
    """module -> the names listed under its heading in docs/api.md, in the page's order."""
    sections: dict[str, list[str]] = {}
    current: list[str] | None = None
    for line in API_PAGE.read_text(encoding="utf-8").splitlines():
        heading = re.match(r"## `([\w.]+)`\s*$", line)
        if heading:
            assert heading[1] not in sections, f"docs/api.md: {heading[1]} has two headings"
            current = sections.setdefault(heading[1], [])
        elif current is not None and (item := re.match(r"- `(\w+)`: \S", line)):
            current.append(item[1])
    return sections


def test_the_page_has_a_heading_for_every_exporting_module() -> None:
    assert sorted(_documented()) == sorted(EXPORTING)


@pytest.mark.parametrize("module_name", EXPORTING)
def test_the_documented_names_are_the_exported_names(module_name: str) -> None:
    module = importlib.import_module(module_name)
    exported = getattr(module, "__all__", None)
    assert exported is not None, f"{module_name} has no __all__"
    assert len(exported) == len(set(exported)), f"{module_name}.__all__ lists a name twice"
    documented = _documented()[module_name]
    assert len(documented) == len(set(documented)), f"docs/api.md: a name of {module_name} twice"
    assert sorted(documented) == sorted(exported), (
        f"{module_name}: only in docs/api.md {sorted(set(documented) - set(exported))}, "
        f"only in __all__ {sorted(set(exported) - set(documented))}"
    )


@pytest.mark.parametrize("module_name", EXPORTING)
def test_every_exported_name_imports(module_name: str) -> None:
    module = importlib.import_module(module_name)
    for name in module.__all__:
        assert getattr(module, name) is not None, f"{module_name}.{name}"
        assert name in dir(module), f"{module_name}.{name} is missing from dir()"
    namespace: dict[str, object] = {}
    exec(f"from {module_name} import *", namespace)
    assert set(namespace) - {"__builtins__"} == set(module.__all__)


def test_a_name_that_is_not_exported_is_an_attribute_error() -> None:
    module = importlib.import_module("flightmix.firmware")
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = module.no_such_name


def test_every_module_inside_a_package_is_private() -> None:
    public = [
        str(p.relative_to(SRC.parent))
        for package in SRC.iterdir()
        if (package / "__init__.py").exists() and not package.name.startswith("_")
        for p in package.glob("*.py")
        if not p.stem.startswith("_")
    ]
    assert public == [], "name implementation modules _name.py and export from __init__"
