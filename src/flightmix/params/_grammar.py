"""The grammar of a rosflight_io parameter file, read once for both of flightmix's readers.

A parameter file is a YAML list of ``{name, type, value}`` mappings. :func:`read_entries` reads
each list item into an :class:`Entry`: its line, name, type code and value as far as they can be
read, and the :class:`Problem` found with it (a malformed entry, a type code that is not a board
type or not the board's type for the name, a value that is not a finite number of its type).

Two readers use it: :func:`flightmix.params.load_params` (strict: it raises on the first problem,
with :attr:`Problem.message`) and :func:`flightmix.check.scan_text` (lenient: it reports what
rosflight_io would skip as findings, worded for ``flightmix check``). Names the board does not have
are read with the type code they came with; what to make of them is the reader's policy.

>>> from flightmix.errors import ParamFileError
>>> root = compose_entries("- {name: PRIMARY_MIXER, type: 9, value: 2}", "p.yaml", ParamFileError)
>>> (entry,) = read_entries(root)
>>> entry.name, entry.code, entry.problem.message
('PRIMARY_MIXER', 9, 'PRIMARY_MIXER: type 9 (REAL32) but the board stores it as 6 (INT32); \
rosflight_io would silently skip it')
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from yaml.nodes import MappingNode, Node, ScalarNode

from flightmix.errors import FlightmixError, ParamError
from flightmix.params._schema import KIND_OF_CODE, SCHEMA, ParamKind, ParamValue, coerce_value
from flightmix.textio import clip
from flightmix.yamlnodes import compose, describe, node_line

__all__ = [
    "ENTRY_KEYS",
    "FLOAT_RE",
    "INT_RE",
    "MAV_PARAM_TYPE_NAMES",
    "NON_FINITE_RE",
    "STR_TAG",
    "YAML_TAG",
    "Entry",
    "Key",
    "Problem",
    "ProblemKind",
    "compose_entries",
    "read_entries",
    "read_entry",
]

#: The keys of one entry, in the order rosflight_io writes them.
ENTRY_KEYS = ("name", "type", "value")

#: MAVLink MAV_PARAM_TYPE names, for messages.
MAV_PARAM_TYPE_NAMES: Mapping[int, str] = {
    1: "UINT8",
    2: "INT8",
    3: "UINT16",
    4: "INT16",
    5: "UINT32",
    6: "INT32",
    7: "UINT64",
    8: "INT64",
    9: "REAL32",
    10: "REAL64",
}

YAML_TAG = "tag:yaml.org,2002:"
STR_TAG = YAML_TAG + "str"
INT_RE = re.compile(r"[-+]?[0-9]+")
#: Also matches every integer.
FLOAT_RE = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?")
NON_FINITE_RE = re.compile(r"[-+]?\.?(?:nan|inf|infinity)", re.IGNORECASE)

#: What is wrong with an entry: its shape (not a mapping, missing, extra or repeated keys, a
#: name that is not a string), its type code (not an integer or not 6/9; not the board's), or
#: its value (not a scalar, not finite, not a number, not whole for an integer, out of range).
ProblemKind = Literal[
    "entry",
    "type",
    "type-board",
    "value-not-scalar",
    "value-not-finite",
    "value-not-number",
    "value-not-whole",
    "value-range",
]


@dataclass(frozen=True)
class Problem:
    """The first problem of an entry: what kind, at which line, and the strict reader's message
    (without the ``file:line:`` prefix)."""

    kind: ProblemKind
    line: int
    message: str


@dataclass(frozen=True)
class Key:
    """A key of an entry that is not one of ``name``, ``type``, ``value`` (or repeats one)."""

    text: str | None
    node: Node
    repeated: bool


@dataclass(frozen=True)
class Entry:
    """One list item of a parameter file, read as far as it can be.

    Attributes
    ----------
    index, line
        Position in the list (0-based) and line of the item in the file.
    node
        The item's YAML node.
    fields
        The first node given for each of ``name``, ``type``, ``value``.
    extra
        Other keys, and repeats of those three, in file order.
    name_text
        The ``name`` as text when it is a YAML string (possibly empty), else ``None``.
    type_text
        The ``type`` scalar's text, stripped, or ``None``.
    code
        The type code when ``type`` is an integer.
    value_text
        The ``value`` scalar's text, or ``None``.
    value
        The value parsed by the type code's kind (6 int32, 9 float32) when it could be.
    problem
        The first problem, or ``None`` for an entry the strict reader accepts.
    """

    index: int
    line: int
    node: Node
    fields: Mapping[str, Node]
    extra: tuple[Key, ...]
    name_text: str | None
    type_text: str | None
    code: int | None
    value_text: str | None
    value: ParamValue | None
    problem: Problem | None

    @property
    def is_mapping(self) -> bool:
        """Whether the item is a mapping at all."""
        return isinstance(self.node, MappingNode)

    @property
    def name(self) -> str | None:
        """The name when it is a non-empty YAML string."""
        return self.name_text or None

    @property
    def missing(self) -> tuple[str, ...]:
        """The keys of ``name``, ``type``, ``value`` the entry does not give."""
        return tuple(k for k in ENTRY_KEYS if k not in self.fields)


def compose_entries(
    text: str, source: str, error_type: type[FlightmixError], *, detailed: bool = False
) -> Node | None:
    """The YAML node tree of a parameter file (``None`` when empty); malformed YAML raises
    ``error_type`` with a one-line located message. Integers of any length are kept: the
    entry reader refuses an out-of-range value at its field."""
    return compose(text, source, error_type, detailed=detailed, max_int_digits=None)


def read_entries(root: Node) -> list[Entry]:
    """Every item of the list ``root`` as an :class:`Entry` (``root`` must be a sequence)."""
    return [read_entry(index, node) for index, node in enumerate(root.value)]


def read_entry(index: int, node: Node) -> Entry:
    """One list item as an :class:`Entry`, with its first problem."""
    line = node_line(node)
    where = f"entry {index + 1}"
    if not isinstance(node, MappingNode):
        shape = Problem(
            "entry",
            line,
            f"{where}: expected a mapping with keys name, type and value, got {describe(node)}",
        )
        return Entry(index, line, node, {}, (), None, None, None, None, None, shape)

    fields, extra, problem = _entry_keys(node, where)
    name_node = fields.get("name")
    name_text: str | None = None
    if isinstance(name_node, ScalarNode) and name_node.tag == STR_TAG:
        name_text = name_node.value
    type_node = fields.get("type")
    type_text = type_node.value.strip() if isinstance(type_node, ScalarNode) else None
    code = (
        int(type_text)
        if type_text is not None and len(type_text) <= 18 and INT_RE.fullmatch(type_text)
        else None  # not an integer, or one too long to be a type (nor for int() to convert)
    )
    value_node = fields.get("value")
    value_text = value_node.value if isinstance(value_node, ScalarNode) else None

    def entry(problem: Problem | None, value: ParamValue | None = None) -> Entry:
        return Entry(
            index,
            line,
            node,
            fields,
            tuple(extra),
            name_text,
            type_text,
            code,
            value_text,
            value,
            problem,
        )

    if problem is None:
        problem = _key_problem(fields, extra, name_text, where, line)
    if problem is not None:
        return entry(problem)
    assert name_text and type_node is not None and value_node is not None
    problem = _type_problem(type_node, name_text, code)
    if problem is not None:
        return entry(problem)
    assert code is not None
    value = _read_value(value_node, name_text, KIND_OF_CODE[code])
    if isinstance(value, Problem):
        return entry(value)
    return entry(None, value)


def _entry_keys(node: MappingNode, where: str) -> tuple[dict[str, Node], list[Key], Problem | None]:
    """An entry's known keys (name -> value node, the first of each), its other keys, and the
    problem of a key given twice."""
    fields: dict[str, Node] = {}
    extra: list[Key] = []
    problem: Problem | None = None
    for key_node, value_node in node.value:
        key = key_node.value if isinstance(key_node, ScalarNode) else None
        if isinstance(key, str) and key in ENTRY_KEYS and key not in fields:
            fields[key] = value_node
            continue
        repeated = isinstance(key, str) and key in fields
        extra.append(Key(key if isinstance(key, str) else None, key_node, repeated))
        if repeated and problem is None:
            problem = Problem("entry", node_line(key_node), f"{where}: key '{key}' given twice")
    return fields, extra, problem


def _key_problem(
    fields: dict[str, Node], extra: list[Key], name_text: str | None, where: str, line: int
) -> Problem | None:
    """The first problem of an entry's keys: a name that is not a string, keys other than name,
    type and value, or one of these missing."""
    name_node = fields.get("name")
    if name_node is not None and not name_text:
        got = describe(name_node)
        if (
            isinstance(name_node, ScalarNode)
            and name_node.value
            and name_node.tag.startswith(YAML_TAG)
        ):
            got += f", which YAML reads as {name_node.tag[len(YAML_TAG) :]}"
        return Problem("entry", node_line(name_node), f"{where}: name must be a string, got {got}")
    prefix = f"{name_text}: " if name_text else f"{where}: "
    if extra:
        shown = [repr(clip(k.text)) if k.text is not None else describe(k.node) for k in extra]
        return Problem(
            "entry",
            line,
            f"{prefix}unexpected key{'s' if len(shown) > 1 else ''} {', '.join(shown)}; "
            "an entry has only name, type and value",
        )
    missing = [k for k in ENTRY_KEYS if k not in fields]
    if missing:
        return Problem(
            "entry",
            line,
            f"{prefix}missing key{'s' if len(missing) > 1 else ''} "
            f"{', '.join(repr(k) for k in missing)}; an entry needs name, type and value",
        )
    return None


def _type_problem(node: Node, name: str, code: int | None) -> Problem | None:
    line = node_line(node)
    if code is None:
        return Problem(
            "type", line, f"{name}: type must be 6 (INT32) or 9 (REAL32), got {describe(node)}"
        )
    if code not in KIND_OF_CODE:
        known = MAV_PARAM_TYPE_NAMES.get(code)
        shown = f"{code} ({known})" if known else str(code)
        return Problem(
            "type",
            line,
            f"{name}: type {shown} is not a type of board parameters (6 = INT32, 9 = REAL32)",
        )
    spec = SCHEMA.get(name)
    if spec is not None and spec.type_code != code:
        return Problem(
            "type-board",
            line,
            f"{name}: type {code} ({MAV_PARAM_TYPE_NAMES[code]}) but the board stores it as "
            f"{spec.type_code} ({MAV_PARAM_TYPE_NAMES[spec.type_code]}); "
            "rosflight_io would silently skip it",
        )
    return None


def _read_value(node: Node, name: str, kind: ParamKind) -> ParamValue | Problem:
    line = node_line(node)
    wanted = "an integer" if kind == "int" else "a number"
    if not isinstance(node, ScalarNode):
        return Problem("value-not-scalar", line, f"{name}: expected {wanted}, got {describe(node)}")
    text = node.value.strip()
    if NON_FINITE_RE.fullmatch(text):
        return Problem("value-not-finite", line, f"{name}: expected a finite number, got {text}")
    if not FLOAT_RE.fullmatch(text):
        return Problem("value-not-number", line, f"{name}: expected {wanted}, got {describe(node)}")
    number: int | float
    if kind == "float":
        # Through a double, as rosflight_io reads it (``as<double>``) before the float32 cast;
        # keeps the sign of -0.
        number = float(text)
    elif INT_RE.fullmatch(text):
        try:
            number = int(text)
        except ValueError:  # more digits than int() converts
            number = math.inf
    else:
        number = float(text)  # "4.0" and "1e3" are whole numbers; rosflight_io reads doubles
        if not number.is_integer():
            return Problem("value-not-whole", line, f"{name}: expected an integer, got {text}")
    try:
        return coerce_value(kind, number)
    except ParamError:
        fits = "an integer that fits in int32" if kind == "int" else "a number that fits in float32"
        return Problem("value-range", line, f"{name}: expected {fits}, got {clip(text)}")
