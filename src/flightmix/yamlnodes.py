"""YAML node helpers shared by the readers that work on PyYAML's node tree (for line numbers).

:func:`compose` parses a text into nodes, raising malformed YAML as a one-line located error of
the caller's type; :func:`node_line` and :func:`describe` give a node's line and a short
description of it for messages.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Literal

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode
from yaml.resolver import Resolver

try:  # libyaml's parser, where PyYAML was built with it
    from yaml.cyaml import CParser  # type: ignore[attr-defined]

    HAVE_LIBYAML = True
except ImportError:  # pragma: no cover - PyYAML without libyaml
    HAVE_LIBYAML = False

from flightmix.errors import FlightmixError, located
from flightmix.textio import clip

__all__ = [
    "MAX_ALIAS_NODES",
    "MAX_DEPTH",
    "MAX_INT_DIGITS",
    "EmptyScalar",
    "compose",
    "describe",
    "node_line",
]

#: Deepest nesting of lists and mappings :func:`compose` accepts (flightmix's files nest a few
#: levels; PyYAML and the readers would otherwise recurse until Python's stack runs out).
MAX_DEPTH = 64

#: Most nodes that aliases (``*name``) may add to a document when expanded, all aliases counted:
#: enough for sharing a few blocks, far too few for an "alias bomb" (nine levels of nine aliases
#: expand to 387 million nodes).
MAX_ALIAS_NODES = 10_000

#: Most digits of an integer :func:`compose` accepts (a float32 or a parameter holds far fewer;
#: Python refuses to convert integers of more than 4,300 digits).
MAX_INT_DIGITS = 100

_INT_TAG = "tag:yaml.org,2002:int"


class _LimitError(Exception):
    """A document past one of :func:`compose`'s limits (``line`` is 1-based)."""

    def __init__(self, line: int, problem: str) -> None:
        super().__init__(problem)
        self.line = line
        self.problem = problem


class _Guard(Composer):
    """A composer that refuses self-reference, deep nesting, alias bombs and huge integers
    (see :func:`compose`), before any reader walks the tree; the parser that feeds it its
    events comes next in the loader's bases."""

    if TYPE_CHECKING:  # supplied by the parser that comes next in the loader's bases

        def peek_event(self) -> Any: ...

        def check_event(self, *choices: Any) -> bool: ...

    def _start_guard(self, max_int_digits: int | None) -> None:
        self._max_int_digits = max_int_digits
        self._depth = 0
        self._nodes = 0
        self._alias_nodes = 0
        self._sizes: dict[int, int] = {}
        self._open: set[str] = set()

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            anchor = event.anchor
            line = int(event.start_mark.line) + 1
            if anchor in self._open:
                raise _LimitError(line, f"alias *{clip(str(anchor))} refers to itself")
            node: Node | None = super().compose_node(parent, index)
            assert node is not None
            self._alias_nodes += self._sizes.get(id(node), 1)
            if self._alias_nodes > MAX_ALIAS_NODES:
                raise _LimitError(line, f"aliases expand to more than {MAX_ALIAS_NODES} nodes")
            return node
        event = self.peek_event()
        line = int(event.start_mark.line) + 1
        anchor = event.anchor
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise _LimitError(line, f"nested more than {MAX_DEPTH} levels deep")
        if anchor is not None:
            self._open.add(anchor)
        before = self._nodes + self._alias_nodes
        node = super().compose_node(parent, index)
        assert node is not None
        self._nodes += 1
        if anchor is not None:
            self._open.discard(anchor)
            self._sizes[id(node)] = self._nodes + self._alias_nodes - before
        self._depth -= 1
        limit = self._max_int_digits
        if (
            limit is not None
            and isinstance(node, ScalarNode)
            and node.tag == _INT_TAG
            and len(node.value) > limit
        ):
            raise _LimitError(
                line, f"an integer of {len(node.value)} characters (at most {limit} digits)"
            )
        return node


class _GuardedLoader(_Guard, yaml.SafeLoader):
    """The guarded composer on PyYAML's Python parser: its messages name what was being parsed
    where a problem was found."""

    def __init__(self, stream: str, max_int_digits: int | None) -> None:
        yaml.SafeLoader.__init__(self, stream)
        self._start_guard(max_int_digits)


if HAVE_LIBYAML:

    class _FastGuardedLoader(_Guard, CParser, SafeConstructor, Resolver):
        """The guarded composer on libyaml's parser (events made in C: 20 times faster on a
        file of thousands of entries). The Python composer is first in the bases, so the
        guards run."""

        def __init__(self, stream: str, max_int_digits: int | None) -> None:
            CParser.__init__(self, stream)
            Composer.__init__(self)
            SafeConstructor.__init__(self)
            Resolver.__init__(self)
            self._start_guard(max_int_digits)


#: Texts longer than this are parsed with libyaml's parser where PyYAML has it (see
#: :func:`compose`); shorter ones with the Python parser, whose messages also name what was
#: being parsed.
FAST_PARSE_CHARS = 64 * 1024

#: How :func:`describe` shows an empty scalar: ``"nothing"`` always; ``"nothing if plain"`` only
#: when it is unquoted (a quoted one shows as ``''``); ``"quoted"``: always as ``''``.
EmptyScalar = Literal["nothing", "nothing if plain", "quoted"]


def node_line(node: Node) -> int:
    """The line (1-based) where ``node`` starts.

    Parameters
    ----------
    node
        A node of a composed YAML document.

    Returns
    -------
    int
        Its line number, counting from 1.
    """
    return int(node.start_mark.line) + 1


def describe(node: Node, *, empty: EmptyScalar = "nothing if plain", limit: int | None = 40) -> str:
    """A short, one-line description of ``node`` for messages: ``a list``, ``a mapping``,
    ``nothing`` or the scalar's text quoted.

    Parameters
    ----------
    node
        A node of a composed YAML document.
    empty
        How an empty scalar is described (see :data:`EmptyScalar`).
    limit
        A scalar's text is cut to this many characters before quoting (see
        :func:`~flightmix.textio.clip`); ``None``: never cut.

    Returns
    -------
    str
        The description.

    Examples
    --------
    >>> describe(yaml.compose("[1, 2]"))
    'a list'
    >>> describe(yaml.compose("''")), describe(yaml.compose("''"), empty="nothing")
    ("''", 'nothing')
    """
    if isinstance(node, SequenceNode):
        return "a list"
    if isinstance(node, MappingNode):
        return "a mapping"
    text = str(node.value)
    if text == "" and (
        empty == "nothing"
        or (empty == "nothing if plain" and isinstance(node, ScalarNode) and node.style is None)
    ):
        return "nothing"
    return repr(text if limit is None else clip(text, limit))


def compose(
    text: str,
    source: str,
    error_type: type[FlightmixError],
    *,
    detailed: bool = False,
    max_int_digits: int | None = MAX_INT_DIGITS,
) -> Node | None:
    """Parse ``text`` into a YAML node tree, raising malformed YAML as a located one-line error.

    Parameters
    ----------
    text
        The YAML text.
    source
        The file name, for messages.
    error_type
        The exception to raise for malformed YAML.
    detailed
        Also name what was being parsed where the problem was found
        (``... (while parsing a flow mapping at line 1)``), and say which character the YAML
        reader refuses and on which line.
    max_int_digits
        Refuse an integer longer than this (``None``: keep every integer, for a reader that
        refuses out-of-range values at their field itself).

    Returns
    -------
    Node or None
        The root node, or ``None`` for an empty document (only comments, or nothing).

    Raises
    ------
    FlightmixError
        An ``error_type`` with the message ``"source:line: malformed YAML: problem"`` (the line
        where known). Besides what PyYAML refuses, the composer refuses (at the line where it
        happens) an alias inside the node it names (``a: &d [*d]``), nesting deeper than
        :data:`MAX_DEPTH`, aliases that expand to more than :data:`MAX_ALIAS_NODES` nodes and
        integers longer than ``max_int_digits``, so that no reader walking the tree
        recurses forever, runs for minutes or fails to convert a number.

    Examples
    --------
    >>> compose("a: &d [*d]", "f.yaml", FlightmixError)
    Traceback (most recent call last):
    ...
    flightmix.errors.FlightmixError: f.yaml:1: malformed YAML: alias *d refers to itself
    """
    kind: type[_Guard] = _GuardedLoader
    if HAVE_LIBYAML and len(text) > FAST_PARSE_CHARS:
        kind = _FastGuardedLoader  # its messages are libyaml's, as precise about the line
    loader: Any = None
    try:
        # The reader checks the characters as it is made: inside the try (a NUL is an error).
        loader = kind(text, max_int_digits)  # type: ignore[call-arg]
        return loader.get_single_node()  # type: ignore[no-any-return]
    except _LimitError as exc:
        raise error_type(located(source, exc.line, f"malformed YAML: {exc.problem}")) from None
    except yaml.YAMLError as exc:
        line, problem = _problem(exc, text, detailed)
        raise error_type(located(source, line, f"malformed YAML: {problem}")) from None
    except RecursionError:
        raise error_type(located(source, None, "malformed YAML: nested too deeply")) from None
    finally:
        if loader is not None:
            loader.dispose()


def _problem(exc: yaml.YAMLError, text: str, detailed: bool) -> tuple[int | None, str]:
    """The line (where known) and one-line text of a PyYAML error (see :func:`compose`)."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = " ".join((exc.problem or exc.context or "cannot parse").split())
        if detailed and exc.context and exc.problem and exc.context_mark is not None:
            context = f"{exc.context} at line {exc.context_mark.line + 1}"
            if problem.startswith("but "):
                problem = f"{context}, {problem}"
            else:
                problem = f"{problem} ({context})"
        return line, problem
    if detailed and isinstance(exc, yaml.reader.ReaderError):
        char = f"#x{exc.character:04x}" if isinstance(exc.character, int) else repr(exc.character)
        return text.count("\n", 0, exc.position) + 1, f"unacceptable character {char}: {exc.reason}"
    return None, " ".join(str(exc).split())
