"""Shared helpers for the ``flightmix check`` tests: the good parameter files and a small
editor that injects one mistake into a copy of one (a faulty file of the corpus).

The good files are ``examples/params/quad_x.yaml`` and ``vtail-board.yaml`` (the bundled
examples) and the files of ``tests/check/corpus/`` (see its README: made with
``flightmix params`` and :func:`flightmix.design.design_mixer`). Every faulty file is generated
by a test from one of them, in the test's temporary directory.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from flightmix.params._schema import SCHEMA

ROOT = Path(__file__).resolve().parents[2]
CORPUS = Path(__file__).parent / "corpus"
AIRFRAMES = CORPUS / "airframes"
EXAMPLES = ROOT / "examples" / "params"

#: name -> (file, airframe to compare with). Each is a good file: no error, no warning.
GOOD: dict[str, tuple[Path, str]] = {
    "quad_x": (EXAMPLES / "quad_x.yaml", "quad_x"),
    "vtail": (EXAMPLES / "vtail-board.yaml", "vtail"),
    "quad_physical": (CORPUS / "quad_x_physical.yaml", str(AIRFRAMES / "quad_x.yaml")),
    "quad_normalised": (CORPUS / "quad_x_normalised.yaml", str(AIRFRAMES / "quad_x.yaml")),
    "fixedwing": (CORPUS / "fixedwing.yaml", "fixedwing"),
    "fixedwing_custom": (
        CORPUS / "fixedwing_custom.yaml",
        str(AIRFRAMES / "fixedwing_aetr.yaml"),
    ),
    "hex_x": (CORPUS / "hex_x.yaml", "hex_x"),
}

_LINE_RE = re.compile(r"- \{name: (\S+), type: (\d+), value: (\S+)\}")


@dataclass
class Entries:
    """The entries of a saver-style parameter file, editable: name -> [type, value text]."""

    items: dict[str, list[str]]
    extra: list[str] = field(default_factory=list)

    @classmethod
    def read(cls, path: Path) -> Entries:
        items: dict[str, list[str]] = {}
        for line in path.read_text(encoding="utf-8").splitlines():
            m = _LINE_RE.fullmatch(line.strip())
            assert m, f"{path}: not in saver style: {line!r}"
            items[m[1]] = [m[2], m[3]]
        return cls(items)

    def text(self) -> str:
        lines = [f"- {{name: {n}, type: {t}, value: {v}}}" for n, (t, v) in self.items.items()]
        return "\n".join([*lines, *self.extra]) + "\n"

    def write(self, path: Path) -> Path:
        path.write_text(self.text(), encoding="utf-8")
        return path

    # -- edits ----------------------------------------------------------------------------------
    def get(self, name: str) -> float:
        return float(self.items[name][1])

    def set(self, name: str, value: object, type_code: int | None = None) -> None:
        old = self.items.get(name)
        spec = SCHEMA.get(name)
        default = str(spec.type_code) if spec is not None else "9"
        code = str(type_code) if type_code is not None else (old[0] if old else default)
        self.items[name] = [code, str(value)]

    def remove(self, name: str) -> None:
        del self.items[name]

    def rename(self, old: str, new: str) -> None:
        self.items = {(new if n == old else n): v for n, v in self.items.items()}

    def append(self, line: str) -> None:
        self.extra.append(line)

    def m(self, a: int, b: int, prefix: str = "PRI") -> float:
        return self.get(f"{prefix}_MIXER_{a}_{b}")

    def set_m(self, a: int, b: int, value: float, prefix: str = "PRI") -> None:
        self.set(f"{prefix}_MIXER_{a}_{b}", repr(float(value)), 9)


Mutation = Callable[[Entries], None]


def sets(**values: object) -> Mutation:
    """A mutation setting parameters (keeping their type codes)."""

    def apply(e: Entries) -> None:
        for name, value in values.items():
            e.set(name, value)

    return apply


def scale_row(row: int, factor: float, outputs: range = range(4)) -> Mutation:
    def apply(e: Entries) -> None:
        for b in outputs:
            e.set_m(row, b, e.m(row, b) * factor)

    return apply


def scale_entry(row: int, col: int, factor: float) -> Mutation:
    def apply(e: Entries) -> None:
        e.set_m(row, col, e.m(row, col) * factor)

    return apply
