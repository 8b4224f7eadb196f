"""The layers of flightmix, kept true: which unit may import which (docs/architecture.md).

Every ``import`` of every module is read with :mod:`ast` (also imports inside functions and under
``TYPE_CHECKING``, which still make a dependency). A *unit* is a top-level package or module of
flightmix (``firmware``, ``errors``, ...); ``<top>`` is ``flightmix/__init__.py`` itself.

:data:`LAYERS` lists the layers bottom up. A unit may import the units of every lower layer and
never a unit of a higher one. Inside a layer its units are independent of each other, unless the
layer is ``ordered``: then a unit may also import the units listed before it in that layer (a
one-way order). There is no exception list: a new dependency that breaks the order means moving
code to the layer it belongs to, not allowing it here.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "flightmix"
ARCHITECTURE = ROOT / "docs" / "architecture.md"


@dataclass(frozen=True)
class Layer:
    """One layer: its name (as in docs/architecture.md) and its units, in their order."""

    name: str
    units: tuple[str, ...]
    #: Whether a unit may import the units listed before it in this layer.
    ordered: bool = False


#: The layers, bottom up.
LAYERS: tuple[Layer, ...] = (
    Layer(
        "utilities", ("errors", "textio", "yamlnodes", "atomic", "jit", "_renamed"), ordered=True
    ),
    Layer("parameters", ("params",)),
    Layer("model", ("model",)),
    Layer("firmware", ("firmware",)),
    Layer("allocation and analysis", ("alloc", "analysis"), ordered=True),
    Layer("tools", ("design", "formats", "check", "sim", "logs", "board", "resolve"), ordered=True),
    Layer("public names", ("<top>",)),
    Layer("pictures", ("plot",)),
    Layer("shells", ("studio", "cli", "__main__"), ordered=True),
)
#: Third-party packages allowed only in these modules.
EXTERNAL_ONLY_IN: dict[str, set[str]] = {
    # The drawing modules of plot.
    "matplotlib": {
        "flightmix.plot._draw",
        "flightmix.plot._sim_trace",
        "flightmix.plot._authority_set",
        "flightmix.plot._authority_panels",
    },
    # Loaded once, for every compiled kernel.
    "numba": {"flightmix.jit"},
    # The studio's web server (the studio extra).
    "starlette": {"flightmix.studio._server"},
    "uvicorn": {"flightmix.studio._server"},
}
#: Units nothing of the core may import: they sit above every other layer.
SHELLS = {"plot", "studio", "cli", "__main__"}


def _position(unit: str) -> tuple[int, int]:
    """(layer index, index inside the layer) of ``unit``."""
    for i, layer in enumerate(LAYERS):
        if unit in layer.units:
            return i, layer.units.index(unit)
    raise KeyError(unit)


def may_import(unit: str, target: str) -> bool:
    """Whether ``unit`` may import ``target`` (both units of :data:`LAYERS`)."""
    if unit == target:
        return True
    (layer, place), (target_layer, target_place) = _position(unit), _position(target)
    if target_layer != layer:
        return target_layer < layer
    return LAYERS[layer].ordered and target_place < place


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


def _unit_graph() -> dict[str, set[str]]:
    """unit -> the other units it imports."""
    graph: dict[str, set[str]] = {}
    for path in FILES:
        unit = _unit(_module_name(path))
        targets = graph.setdefault(unit, set())
        for _, imported in _imports(path):
            if imported.split(".")[0] == "flightmix" and _unit(imported) != unit:
                targets.add(_unit(imported))
    return graph


def _a_cycle(graph: dict[str, set[str]]) -> list[str]:
    """One cycle of ``graph`` as a path ``[a, b, ..., a]``, or ``[]`` when it has none."""
    state: dict[str, int] = {}  # 1: on the current path, 2: done
    path: list[str] = []

    def visit(node: str) -> list[str]:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return [*path[path.index(nxt) :], nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return []

    for node in sorted(graph):
        if node not in state and (found := visit(node)):
            return found
    return []


def test_every_unit_is_in_exactly_one_layer() -> None:
    listed = [u for layer in LAYERS for u in layer.units]
    assert len(listed) == len(set(listed)), "a unit is listed twice"
    units = {_unit(_module_name(p)) for p in FILES}
    assert units - set(listed) == set(), "add the unit to LAYERS and to docs/architecture.md"
    assert set(listed) - units == set(), "LAYERS names a unit that does not exist"


@pytest.mark.parametrize("path", FILES, ids=lambda p: _module_name(p))
def test_import_directions(path: Path) -> None:
    module = _module_name(path)
    unit = _unit(module)
    wrong = []
    for line, imported in _imports(path):
        top = imported.split(".")[0]
        if top == "flightmix":
            target = _unit(imported)
            if not may_import(unit, target):
                wrong.append(f"line {line}: imports {imported} ({unit} may not import {target})")
        elif top in EXTERNAL_ONLY_IN and module not in EXTERNAL_ONLY_IN[top]:
            wrong.append(f"line {line}: imports {top} (only in {sorted(EXTERNAL_ONLY_IN[top])})")
    assert wrong == [], f"{module}: " + "; ".join(wrong)


def test_the_unit_import_graph_has_no_cycle() -> None:
    assert _a_cycle(_unit_graph()) == []


def test_the_cycle_finder_finds_a_cycle() -> None:
    assert _a_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _a_cycle({"a": {"b"}, "b": set()}) == []


def test_the_shells_are_the_top_layers() -> None:
    shell_layers = {_position(u)[0] for u in SHELLS}
    core_layers = {_position(u)[0] for layer in LAYERS for u in layer.units if u not in SHELLS}
    assert min(shell_layers) > max(core_layers)
    assert all(set(LAYERS[i].units) <= SHELLS for i in shell_layers)


def _architecture_table() -> list[tuple[str, tuple[str, ...]]]:
    """(layer, units) of each row of the layer table in docs/architecture.md, in order."""
    rows: list[tuple[str, tuple[str, ...]]] = []
    lines = ARCHITECTURE.read_text(encoding="utf-8").splitlines()
    start = next(i for i, ln in enumerate(lines) if re.match(r"\|\s*Layer\s*\|\s*Units\s*\|", ln))
    for ln in lines[start + 2 :]:
        if not ln.startswith("|"):
            break
        cells = [c.strip() for c in ln.strip().strip("|").split("|")]
        rows.append((cells[0], tuple(re.findall(r"`([^`]+)`", cells[1]))))
    return rows


def test_the_architecture_page_lists_the_layers_of_this_test() -> None:
    assert _architecture_table() == [(layer.name, layer.units) for layer in LAYERS]
