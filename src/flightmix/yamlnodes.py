"""YAML node helpers shared by the readers that work on PyYAML's node tree (for line numbers).

:func:`compose` parses a text into nodes, raising malformed YAML as a one-line located error of
the caller's type; :func:`node_line` and :func:`describe` give a node's line and a short
description of it for messages.
"""

from __future__ import annotations

from typing import Literal

import yaml
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.errors import FlightmixError, located
from flightmix.textio import clip

__all__ = ["EmptyScalar", "compose", "describe", "node_line"]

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
    text: str, source: str, error_type: type[FlightmixError], *, detailed: bool = False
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

    Returns
    -------
    Node or None
        The root node, or ``None`` for an empty document (only comments, or nothing).

    Raises
    ------
    FlightmixError
        An ``error_type`` with the message ``"source:line: malformed YAML: problem"`` (the line
        where known), or ``"source: malformed YAML: nested too deeply"``.
    """
    try:
        return yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        line, problem = _problem(exc, text, detailed)
        raise error_type(located(source, line, f"malformed YAML: {problem}")) from None
    except RecursionError:
        raise error_type(located(source, None, "malformed YAML: nested too deeply")) from None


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
