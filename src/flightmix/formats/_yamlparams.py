"""Flat YAML mappings with the line of every key, for the readers of other tools' YAML files.

:func:`yaml_mapping` composes a YAML text and returns a nested dictionary of
:class:`Located` values (the Python value and its line); numeric-looking strings that PyYAML
(YAML 1.1) leaves as text (``-.99``, ``1e-3``) are read as numbers, as ROS 2 reads them.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.errors import FormatError, located
from flightmix.yamlnodes import compose, node_line

__all__ = ["Located", "number", "yaml_root"]

_NUMBER_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
_CONSTRUCTOR = yaml.constructor.SafeConstructor()


@dataclass(frozen=True)
class Located:
    """A value read from a YAML file and the line (1-based) it is on."""

    value: Any
    line: int


def _value(node: Node, source: str) -> Located:
    line = node_line(node)
    if isinstance(node, MappingNode):
        out: dict[str, Located] = {}
        for key_node, value_node in node.value:
            if not isinstance(key_node, ScalarNode):
                raise FormatError(located(source, node_line(key_node), "keys must be names"))
            key = str(key_node.value)
            if key in out:
                raise FormatError(
                    located(
                        source,
                        node_line(key_node),
                        f"{key}: given twice (first at line {out[key].line})",
                    )
                )
            child = _value(value_node, source)
            out[key] = Located(child.value, node_line(key_node))
        return Located(out, line)
    if isinstance(node, SequenceNode):
        return Located([_value(item, source) for item in node.value], line)
    try:
        value = _CONSTRUCTOR.construct_object(node, deep=True)
    except yaml.YAMLError:
        value = node.value
    if (
        isinstance(value, str)
        and getattr(node, "style", None) is None
        and _NUMBER_RE.fullmatch(value.strip())
    ):
        value = float(value)
    return Located(value, line)


def yaml_root(text: str, source: str) -> Located | None:
    """The YAML document of ``text`` as nested :class:`Located` values (``None`` if empty)."""
    root = compose(text, source, FormatError)
    return None if root is None else _value(root, source)


def number(item: Located, source: str, name: str, *, integer: bool = False) -> float:
    """The finite number held by ``item`` (an integer when ``integer``), else a one-line error
    ``source:line: name: expected ...``."""
    v = item.value
    ok = not isinstance(v, bool) and isinstance(v, int | float)
    if integer:
        ok = ok and float(v).is_integer()
    if not ok or not math.isfinite(float(v)):
        what = "an integer" if integer else "a number"
        shown = "a mapping" if isinstance(v, dict) else "a list" if isinstance(v, list) else repr(v)
        raise FormatError(located(source, item.line, f"{name}: expected {what}, got {shown}"))
    return float(v)
