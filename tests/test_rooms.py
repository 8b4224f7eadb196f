"""Smaller rooms, kept small: no function body over :data:`MAX_FUNCTION_LINES` lines and no file
over :data:`MAX_FILE_LINES` lines in ``src/flightmix`` (issue 23).

Every module is read with :mod:`ast`. A function's length is the lines of its body, from its
first statement (the docstring, if any) to its last line; nested functions and methods are
measured on their own too. Two kinds of code are left out:

- numba kernels: a function that a module hands to :func:`flightmix.jit.njit` (``njit(...)(f)``,
  or ``k = njit(...)`` then ``k(f)``, under whatever name the module imports ``njit`` as). A
  kernel is one compiled loop, and splitting it costs calls in the compiled code;
- generated code (``board/_dialect``), which is written by a generator, not by us.

:data:`REMAINING_FUNCTIONS` and :data:`REMAINING_FILES` list the giants that are still there,
with their lengths. The test requires the lists to be exactly the current giants, and a listed
one to be no longer than listed: the tables can only shrink. Fixing a giant fails the test until
its row is removed; a new giant (or a listed one that grows) fails it at once. The message
prints today's table, to copy once the change is the one meant (a split, not a new giant).
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "flightmix"

#: The longest function body allowed, in lines (numba kernels excepted).
MAX_FUNCTION_LINES = 80
#: The longest module allowed, in lines.
MAX_FILE_LINES = 600
#: Folders of generated code, relative to ``src/flightmix``.
GENERATED = ("board/_dialect",)

#: The functions still over :data:`MAX_FUNCTION_LINES`: ``path::qualified name`` -> body lines.
#: Only ever remove rows (or lower a count after shortening one).
REMAINING_FUNCTIONS: dict[str, int] = {}

#: The modules still over :data:`MAX_FILE_LINES`: path -> lines. Only ever remove rows (or
#: lower a count).
REMAINING_FILES: dict[str, int] = {}


def _modules() -> list[Path]:
    """The hand-written modules of flightmix."""
    generated = [SRC / g for g in GENERATED]
    return [p for p in sorted(SRC.rglob("*.py")) if not any(p.is_relative_to(g) for g in generated)]


def _njit_names(tree: ast.Module) -> set[str]:
    """The names a module calls :func:`flightmix.jit.njit` by (``njit``, ``_njit``, ...)."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module == "flightmix.jit":
            names |= {a.asname or a.name for a in node.names if a.name == "njit"}
    return names


def _kernels(tree: ast.Module) -> set[str]:
    """The names of the functions a module compiles with numba."""
    njit = _njit_names(tree)
    if not njit:
        return set()

    def is_njit_call(node: ast.expr) -> bool:
        return (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and (node.func.id in njit)
        )

    # Decorators made once and applied many times: ``_jit = njit(cache=True)``.
    compilers = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and is_njit_call(node.value):
            compilers |= {t.id for t in node.targets if isinstance(t, ast.Name)}
    kernels = set()
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        compiles = is_njit_call(node.func) or (
            isinstance(node.func, ast.Name) and node.func.id in compilers
        )
        if compiles:
            kernels |= {a.id for a in node.args if isinstance(a, ast.Name)}
    return kernels


def _function_lengths(path: Path) -> dict[str, int]:
    """Every function of a module that is not a numba kernel: qualified name -> body lines."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    kernels = _kernels(tree)
    lengths: dict[str, int] = {}

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                name = prefix + child.name
                assert child.end_lineno is not None
                if not (prefix == "" and child.name in kernels):
                    lengths[name] = child.end_lineno - child.body[0].lineno + 1
                visit(child, name + ".")
            elif isinstance(child, ast.ClassDef):
                visit(child, prefix + child.name + ".")
            else:
                visit(child, prefix)

    visit(tree, "")
    return lengths


def _relative(path: Path) -> str:
    return path.relative_to(SRC).as_posix()


def current_function_giants() -> dict[str, int]:
    """The functions over :data:`MAX_FUNCTION_LINES` today: ``path::name`` -> body lines."""
    return {
        f"{_relative(p)}::{name}": n
        for p in _modules()
        for name, n in _function_lengths(p).items()
        if n > MAX_FUNCTION_LINES
    }


def current_file_giants() -> dict[str, int]:
    """The modules over :data:`MAX_FILE_LINES` today: path -> lines."""
    sizes = {_relative(p): len(p.read_text(encoding="utf-8").splitlines()) for p in _modules()}
    return {path: n for path, n in sizes.items() if n > MAX_FILE_LINES}


def _compare(kind: str, current: dict[str, int], listed: dict[str, int], limit: int) -> None:
    new = {k: v for k, v in current.items() if k not in listed}
    fixed = sorted(k for k in listed if k not in current)
    grown = {k: (listed[k], v) for k, v in current.items() if k in listed and v > listed[k]}
    problems = []
    if new:
        problems.append(f"new {kind} over {limit} lines (split them): {new}")
    if grown:
        problems.append(f"listed {kind} grew (listed, now): {grown}")
    if fixed:
        problems.append(f"{kind} now within {limit} lines: remove them from the table: {fixed}")
    table = "".join(f'    "{k}": {v},\n' for k, v in sorted(current.items()))
    assert not problems, "; ".join(problems) + f"\nthe {kind} today:\n{table}"


def test_no_new_long_function() -> None:
    _compare("functions", current_function_giants(), REMAINING_FUNCTIONS, MAX_FUNCTION_LINES)


def test_no_new_long_file() -> None:
    _compare("files", current_file_giants(), REMAINING_FILES, MAX_FILE_LINES)


def test_kernels_are_found() -> None:
    """The kernel rule finds the long kernels (so it does not silently exempt nothing)."""
    firmware_kernel = _function_lengths(SRC / "firmware" / "_kernel.py")
    physics = _function_lengths(SRC / "sim" / "_physics.py")
    assert "_mix_block" not in firmware_kernel and "mix_one" not in firmware_kernel
    assert "_derivative" not in physics
    # A function of a kernel module that is not compiled is still measured.
    assert "steady_omega" in physics


def test_tables_are_sorted() -> None:
    """The tables stay easy to read and to merge."""
    assert list(REMAINING_FUNCTIONS) == sorted(REMAINING_FUNCTIONS)
    assert list(REMAINING_FILES) == sorted(REMAINING_FILES)
