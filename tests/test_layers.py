"""The package map of the README, kept true: which flightmix package may import which.

Every ``import`` of every module is read with :mod:`ast` (also imports inside functions, which
still make a dependency). A *unit* is a top-level package or module of flightmix (``firmware``,
``errors``, ...); ``<top>`` is ``flightmix/__init__.py`` itself.

Adjust :data:`ALLOWED` when a layer lands (the ``model`` branch adds ``model``, ``analysis`` and
``alloc``; their rows are here already, so they are checked as soon as they exist).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "flightmix"

#: The "core": everything that is neither a shell (plot, cli) nor the top-level re-exports.
UTIL = {"errors", "textio", "yamlnodes", "atomic", "jit"}
#: unit -> the flightmix units it may import (itself always allowed); a dotted entry such as
#: ``firmware.schema`` allows that module (and its submodules) only.
ALLOWED: dict[str, set[str]] = {
    "errors": set(),
    "textio": {"errors"},
    "yamlnodes": {"errors", "textio"},
    "atomic": {"errors"},
    "jit": set(),
    # The value layer: nothing of flightmix but the errors and the firmware's constants/schema.
    "model": {"errors", "constants", "firmware.schema", "firmware.names"},
    # The firmware-equivalent mixer: parameter sets are its input (params.paramset).
    "firmware": {*UTIL, "params", "model"},
    "params": {*UTIL, "firmware", "model"},
    # The allocators use the attainable set's geometry (which imports nothing of alloc).
    "alloc": {*UTIL, "model", "firmware", "params", "analysis.attainable"},
    "analysis": {*UTIL, "model", "firmware", "params", "alloc"},
    # The exact CSV reader (commands) and the chunked readers and writers (logs) are one layer.
    "commands": {*UTIL, "firmware", "model", "logs"},
    "logs": {*UTIL, "firmware", "model", "commands"},
    "design": {*UTIL, "firmware", "params", "model", "analysis", "alloc"},
    "check": {*UTIL, "firmware", "params", "design", "formats", "model", "analysis", "alloc"},
    "formats": {*UTIL, "firmware", "params", "design", "model", "analysis", "alloc"},
    # The simulator runs check's rules before flying (check imports nothing of sim).
    "sim": {*UTIL, "firmware", "params", "design", "check", "model", "analysis", "alloc"},
    "board": {*UTIL, "firmware", "params", "check", "model"},
    # Pictures: may read everything of the core, never the CLI.
    "plot": {*UTIL, "firmware", "params", "design", "formats", "check", "model", "analysis",
             "alloc", "sim"},
    # The shell: may import everything.
    "cli": {"*"},
    "__main__": {"cli"},
    # The public re-exports of flightmix/__init__.py: the core, not the shells.
    "<top>": {*UTIL, "firmware", "params", "design", "formats", "check", "model", "analysis",
              "alloc", "sim"},
}
#: Third-party packages allowed only in these modules (plus ``*`` for anywhere).
EXTERNAL_ONLY_IN: dict[str, set[str]] = {
    # The drawing modules of plot.
    "matplotlib": {
        "flightmix.plot.draw",
        "flightmix.plot.sim_trace",
        "flightmix.plot.authority_set",
    },
    # Loaded once, for every compiled kernel.
    "numba": {"flightmix.jit"},
}
#: Units nothing in the core may import.
SHELLS = {"plot", "cli", "__main__"}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    return ".".join(rel.parts).removesuffix(".__init__")


def _unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "<top>"


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, imported module) for every import in the file; ``from flightmix import x`` gives
    ``flightmix.x`` when ``x`` is a module or package of flightmix."""
    out: list[tuple[int, str]] = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "flightmix":
                for a in node.names:
                    sub = SRC / a.name
                    is_mod = sub.is_dir() or sub.with_suffix(".py").exists()
                    out.append((node.lineno, f"flightmix.{a.name}" if is_mod else "flightmix"))
            else:
                out.append((node.lineno, node.module))
    return out


FILES = sorted(SRC.rglob("*.py"))


def test_every_unit_has_a_rule() -> None:
    units = {_unit(_module_name(p)) for p in FILES}
    assert units - set(ALLOWED) == set(), "add a row to ALLOWED (and a line to the README map)"


@pytest.mark.parametrize("path", FILES, ids=lambda p: _module_name(p))
def test_import_directions(path: Path) -> None:
    module = _module_name(path)
    unit = _unit(module)
    allowed = ALLOWED[unit]
    wrong = []
    for line, imported in _imports(path):
        top = imported.split(".")[0]
        if top == "flightmix":
            target = _unit(imported)
            if target == unit or "*" in allowed:
                continue
            dotted = imported.removeprefix("flightmix.")
            ok = target in allowed or any(
                dotted == a or dotted.startswith(a + ".") for a in allowed
            )
            if not ok:
                wrong.append(f"line {line}: imports {imported} ({unit} may not import {target})")
        elif top in EXTERNAL_ONLY_IN and module not in EXTERNAL_ONLY_IN[top]:
            wrong.append(f"line {line}: imports {top} (only in {sorted(EXTERNAL_ONLY_IN[top])})")
    assert wrong == [], f"{module}: " + "; ".join(wrong)


def test_no_core_rule_allows_a_shell() -> None:
    for unit, allowed in ALLOWED.items():
        if unit not in SHELLS:
            assert not allowed & SHELLS, unit
