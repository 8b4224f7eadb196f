"""Airframe files' YAML read with the line of every field: the reading shared by the flightmix
format (:mod:`flightmix.formats._flightmix_file`) and roscopter's frame configuration
(:mod:`flightmix.formats._roscopter`).

:func:`read_mapping` turns a file's text into a :class:`FieldMap` whose typed getters raise
one-line :class:`~flightmix.errors.AirframeError` naming file, line and field; what the values
may be is :meth:`flightmix.model._airframe.Airframe.checked`'s to say.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterator
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.errors import AirframeError, located
from flightmix.model import field_line
from flightmix.params import short
from flightmix.textio import close_matches
from flightmix.yamlnodes import compose, describe, node_line

__all__ = [
    "MAX_MAGNITUDE",
    "MIN_MAGNITUDE",
    "FieldList",
    "FieldMap",
    "FieldReader",
    "as_map",
    "plain",
    "read_mapping",
    "read_number",
    "read_vector",
    "show",
]

#: The largest and smallest (non-zero) magnitude of any number of an airframe file, in its SI
#: units: a PWM rate of 600 kHz (DShot600) and a C_Q or an inertia of 1e-6 fit with room to
#: spare; 1e300 or 5e-324 would overflow the mixer's float32 or the design's arithmetic.
MAX_MAGNITUDE = 1e7
MIN_MAGNITUDE = 1e-9

_FLOAT_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")


def read_mapping(text: str, source: str) -> tuple[FieldReader, FieldMap]:
    """The top-level mapping of an airframe file, and the reader that holds its field lines.

    Parameters
    ----------
    text
        The file's text.
    source
        The file's name, for messages.

    Returns
    -------
    tuple of FieldReader and FieldMap
        The reader (its ``lines`` hold the line of every field path read so far, its
        ``warnings`` the remarks) and the file's top level.

    Raises
    ------
    AirframeError
        The text is not YAML, or its top level is not a mapping; a key is not a name or is
        given twice.
    """
    reader = FieldReader(source)
    root = compose(text, source, AirframeError)
    if not isinstance(root, MappingNode):
        what = "nothing" if root is None else describe(root, empty="quoted", limit=None)
        raise AirframeError(
            located(
                source,
                None if root is None else node_line(root),
                f"expected a mapping of airframe fields, got {what}",
            )
        )
    return reader, reader.mapping(root, "")


class FieldReader:
    """Turns a YAML node tree into plain values, recording the line of every field path."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.lines: dict[str, int] = {}
        self.warnings: list[str] = []
        self._constructor = yaml.constructor.SafeConstructor()

    def error(self, path: str, message: str) -> AirframeError:
        line = field_line(self.lines, path)
        return AirframeError(located(self.source, line, f"{path}: {message}" if path else message))

    def value(self, node: Node, path: str) -> Any:
        self.lines.setdefault(path, node_line(node))
        if isinstance(node, MappingNode):
            return self.mapping(node, path)
        if isinstance(node, SequenceNode):
            return FieldList(
                [self.value(item, f"{path}[{i}]") for i, item in enumerate(node.value)], path
            )
        try:
            return self._constructor.construct_object(node, deep=True)
        except yaml.YAMLError:
            return node.value

    def mapping(self, node: MappingNode, path: str) -> FieldMap:
        if path:
            self.lines.setdefault(path, node_line(node))
        values: dict[str, Any] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode) or not isinstance(key_node.value, str):
                raise AirframeError(
                    located(
                        self.source,
                        node_line(key_node),
                        f"{path or 'top level'}: keys must be names",
                    )
                )
            key = str(key_node.value)
            child = f"{path}.{key}" if path else key
            if key in values:
                raise AirframeError(
                    located(
                        self.source,
                        node_line(key_node),
                        f"{child}: given twice (first at line {self.lines[child]})",
                    )
                )
            self.lines[child] = node_line(key_node)
            values[key] = self.value(value_node, child)
        return FieldMap(self, values, path)


class FieldList(list[Any]):
    """A list that remembers its field path."""

    def __init__(self, items: list[Any], path: str) -> None:
        super().__init__(items)
        self.path = path


class FieldMap:
    """A mapping read from the file, with typed getters that raise located errors."""

    def __init__(self, reader: FieldReader, values: dict[str, Any], path: str) -> None:
        self.reader = reader
        self.values = values
        self.path = path

    def child(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def error(self, key: str, message: str) -> AirframeError:
        return self.reader.error(self.child(key) if key else self.path, message)

    def has(self, key: str) -> bool:
        return key in self.values

    def check_keys(self, allowed: tuple[str, ...], what: str) -> None:
        for key in self.values:
            if key not in allowed:
                close = close_matches(key, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise self.error(
                    key, f"unknown field of {what}{hint} (fields: {', '.join(allowed)})"
                )

    def require(self, key: str, what: str) -> Any:
        if key not in self.values:
            if self.path:
                raise self.reader.error(self.path, f"missing field {key!r} ({what})")
            raise AirframeError(located(self.reader.source, None, f"{key}: missing ({what})"))
        return self.values[key]

    def number(self, key: str, what: str, default: float | None = None) -> float:
        if key not in self.values:
            if default is not None:
                return default
            self.require(key, what)
        return read_number(self.values[key], self.child(key), self.reader)

    def positive(self, key: str, what: str, default: float | None = None) -> float:
        x = self.number(key, what, default)
        if x <= 0.0:
            raise self.error(key, f"expected a positive number ({what}), got {x:g}")
        return x

    def integer(self, key: str, what: str) -> int:
        raw = self.require(key, what)
        if isinstance(raw, bool) or not isinstance(raw, int):
            if isinstance(raw, float) and raw.is_integer():
                return int(raw)
            raise self.error(key, f"expected an integer ({what}), got {show(raw)}")
        return raw

    def text(
        self, key: str, what: str, default: str | None = None, max_chars: int | None = None
    ) -> str:
        if key not in self.values and default is not None:
            return default
        raw = self.require(key, what)
        if not isinstance(raw, str) or not raw.strip():
            raise self.error(key, f"expected a text ({what}), got {show(raw)}")
        text = raw.strip()
        if max_chars is not None and len(text) > max_chars:
            raise self.error(
                key, f"expected at most {max_chars} characters ({what}), got {len(text)}"
            )
        return text

    def vector(
        self, key: str, what: str, default: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        if key not in self.values and default is not None:
            return default
        return read_vector(self.require(key, what), self.child(key), self.reader)

    def sub(self, key: str, what: str) -> FieldMap:
        raw = self.require(key, what)
        if not isinstance(raw, FieldMap):
            raise self.error(key, f"expected a mapping ({what}), got {show(raw)}")
        return raw

    def items(self, key: str, what: str) -> Iterator[tuple[Any, str]]:
        if key not in self.values:
            return iter(())
        raw = self.values[key]
        if raw is None:
            return iter(())
        if not isinstance(raw, FieldList):
            raise self.error(key, f"expected a list ({what}), got {show(raw)}")
        return ((item, f"{raw.path}[{i}]") for i, item in enumerate(raw))


def show(value: object) -> str:
    if isinstance(value, FieldMap):
        return "a mapping"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if value is None:
        return "nothing"
    return short(value)


def read_number(raw: object, path: str, reader: FieldReader) -> float:
    if isinstance(raw, bool):
        raise reader.error(path, f"expected a number, got {show(raw)}")
    if isinstance(raw, int | float):
        x = float(raw)
    elif isinstance(raw, str) and _FLOAT_RE.fullmatch(raw.strip()):
        x = float(raw)  # PyYAML reads 1e-3 (no dot) as text
    else:
        raise reader.error(path, f"expected a number, got {show(raw)}")
    if not math.isfinite(x):
        raise reader.error(path, f"expected a finite number, got {show(raw)}")
    if abs(x) > MAX_MAGNITUDE or 0.0 < abs(x) < MIN_MAGNITUDE:
        raise reader.error(
            path,
            f"expected a number between {MIN_MAGNITUDE:g} and {MAX_MAGNITUDE:g} in size "
            f"(or 0), got {show(raw)}: no airframe value is that "
            f"{'large' if abs(x) > 1 else 'small'} in SI units",
        )
    return x


def read_vector(raw: object, path: str, reader: FieldReader) -> tuple[float, float, float]:
    if not isinstance(raw, list):
        raise reader.error(path, f"expected a list of 3 numbers [x, y, z], got {show(raw)}")
    if len(raw) != 3:
        raise reader.error(path, f"expected 3 numbers [x, y, z], got {len(raw)}")
    x, y, z = (read_number(v, f"{path}[{i}]", reader) for i, v in enumerate(raw))
    return (x, y, z)


def plain(raw: object) -> Any:
    """A value read from the file as plain data (mappings as dicts, lists as lists), for the
    model's validation to quote."""
    if isinstance(raw, FieldMap):
        return {k: plain(v) for k, v in raw.values.items()}
    if isinstance(raw, list):
        return [plain(v) for v in raw]
    return raw


def as_map(item: object, path: str, reader: FieldReader, what: str) -> FieldMap:
    if not isinstance(item, FieldMap):
        raise reader.error(path, f"expected a mapping ({what}), got {show(item)}")
    return item
