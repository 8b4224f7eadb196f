"""Read and write rosflight_io parameter files (``param_load_from_file``, ``param_save_to_file``).

A parameter file is a YAML list of ``{name, type, value}`` mappings, ``type`` being the MAVLink
parameter type (6 = INT32, 9 = REAL32). rosflight_io saves one flow mapping per line, sorted by
name, each float32 value widened to double and printed with 16 significant digits::

    - {name: ARM_SPIN_MOTORS, type: 6, value: 1}
    - {name: RC_ARM_THRESHOLD, type: 9, value: 0.1500000059604645}

flightmix writes the same lines, with each float32 value in its shortest round-trip form
(``0.15``, not ``0.1500000059604645``; :func:`real32_text`): rosflight_io and the board read it
back to the same float32 bits.

:func:`loads_params` also reads block mappings and comments. Where rosflight_io silently skips an
entry (a name the board does not have is kept here, see below; a type that disagrees with the
board) or silently lets a later entry win (duplicate names), flightmix refuses the file with a
one-line message naming file, line and parameter. Names the board does not have are kept, with
their own type code, so that reading a file and writing it back loses nothing.

Numbers are parsed from the scalar text, not from YAML's typing (PyYAML reads ``1e+20`` as a
string): a type-9 value is parsed as a double and rounded to float32, as rosflight_io and the board
do; a type-6 value must be a whole number that fits in int32.

>>> p = loads_params("- {name: RC_ARM_THRESHOLD, type: 9, value: 0.15}")
>>> p["RC_ARM_THRESHOLD"]
0.15000000596046448
>>> print(dumps_params(p), end="")
- {name: RC_ARM_THRESHOLD, type: 9, value: 0.15}
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Callable
from typing import cast

import numpy as np
import yaml
from yaml.nodes import Node, ScalarNode, SequenceNode

from flightmix.atomic import write_text_atomic
from flightmix.errors import ParamError, ParamFileError, expect_type, located
from flightmix.params._grammar import (  # re-exported: the grammar is defined there
    ENTRY_KEYS as ENTRY_KEYS,
)
from flightmix.params._grammar import MAV_PARAM_TYPE_NAMES as MAV_PARAM_TYPE_NAMES
from flightmix.params._grammar import STR_TAG, compose_entries, read_entries
from flightmix.params._paramset import ParamSet
from flightmix.params._schema import (
    KIND_OF_CODE,
    ParamValue,
    coerce_value,
)
from flightmix.textio import read_text
from flightmix.yamlnodes import describe, node_line

__all__ = ["dumps_params", "load_params", "loads_params", "real32_text", "save_params"]

_PLAIN_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: The tag PyYAML's SafeLoader gives a plain (unquoted) scalar, e.g. bool for ``yes``.
_resolve_plain = cast(
    Callable[[type[Node], str, tuple[bool, bool]], str], yaml.resolver.Resolver().resolve
)


# -- reading ------------------------------------------------------------------------------------
def load_params(path: str | os.PathLike[str]) -> ParamSet:
    """Read the parameter file at ``path``.

    Parameters
    ----------
    path
        A parameter file as rosflight_io writes or reads it. Messages name it as given.

    Returns
    -------
    ParamSet
        The parameters in the file, with ``source`` set to ``path`` and ``lines`` to the line
        of each entry.

    Raises
    ------
    ParamFileError
        The file cannot be read (``"path: cannot read: reason"``), or its contents are wrong (see
        :func:`loads_params`).
    """
    source, text = read_text(path, ParamFileError)
    return loads_params(text, source)


def loads_params(text: str, source: str = "<string>") -> ParamSet:
    """Read a parameter file from ``text``.

    Both the saver's style (one flow mapping per line) and block mappings are read; comments are
    allowed. An empty text, a text of only comments and an empty list give an empty set.

    Parameters
    ----------
    text
        The contents of a parameter file.
    source
        The file name to use in messages and to record in the result.

    Returns
    -------
    ParamSet
        The parameters in file order: board parameters with the board's type, names the board
        does not have with the type code (6 or 9) they came with. ``source`` and ``lines`` (name ->
        line of its entry) are recorded.

    Raises
    ------
    ParamFileError
        With a one-line message ``source:line: NAME: problem`` (as much as is known) for:
        malformed YAML; a top level that is not a list; an entry that is not a mapping; an entry
        with missing, extra or repeated keys; a name that is not a string; a type code other than
        6 and 9; a type code that disagrees with the board's for the name; a value that is not a
        finite number of its type; a name defined twice.

    Examples
    --------
    >>> loads_params("- {name: PRIMARY_MIXER, type: 9, value: 2}", "params.yaml")
    Traceback (most recent call last):
    ...
    flightmix.errors.ParamFileError: params.yaml:1: PRIMARY_MIXER: type 9 (REAL32) but the board \
stores it as 6 (INT32); rosflight_io would silently skip it
    """
    expect_type(text, str, "text", "the text of a parameter file (str)")
    root = compose_entries(text, source, ParamFileError, detailed=True)
    if root is None:
        return ParamSet({}, {}, source, {})
    if not isinstance(root, SequenceNode):
        raise ParamFileError(
            located(
                source,
                node_line(root),
                f"expected a list of {{name, type, value}} entries, got {describe(root)}",
            )
        )
    data: dict[str, ParamValue] = {}
    codes: dict[str, int] = {}
    lines: dict[str, int] = {}
    texts: dict[str, str] = {}
    for entry in read_entries(root):
        if entry.problem is not None:
            raise ParamFileError(located(source, entry.problem.line, entry.problem.message))
        name, code, value = entry.name, entry.code, entry.value
        assert name is not None and code is not None and value is not None
        if name in lines:
            raise ParamFileError(
                located(
                    source,
                    entry.line,
                    f"{name}: also defined at line {lines[name]}; "
                    "rosflight_io would silently apply the last",
                )
            )
        data[name] = value
        codes[name] = code
        lines[name] = entry.line
        if code == 9 and entry.value_text is not None:
            texts[name] = entry.value_text
    return ParamSet(data, codes, source, lines, texts)


# -- writing ------------------------------------------------------------------------------------
def dumps_params(params: ParamSet) -> str:
    """The text of a parameter file holding ``params``, in rosflight_io's saver's layout.

    One flow mapping per line, sorted by name (plain string order), type 6 values as integers,
    type 9 values in their shortest round-trip form (:func:`real32_text`: ``0.15``, ``25``,
    ``1e+20``, a negative zero as ``0``), which rosflight_io, the board and :func:`loads_params`
    read back to the same float32 (a zero to the same zero). rosflight_io's own saver prints
    the float32 widened to double with 16 digits (``0.1500000059604645``): the same value.
    An empty set is written as ``[]``. A name that would not read back as a plain YAML string
    (possible only for names the board does not have) is written double-quoted.

    Parameters
    ----------
    params
        The parameters to write.

    Returns
    -------
    str
        The file text, ending in a newline.

    Raises
    ------
    ParamError
        A value does not fit its type code, or a type code is not 6 or 9.

    Examples
    --------
    >>> p = ParamSet.from_mapping({"PRIMARY_MIXER": 10, "MOTOR_IDLE_THR": 0.15})
    >>> print(dumps_params(p), end="")
    - {name: MOTOR_IDLE_THR, type: 9, value: 0.15}
    - {name: PRIMARY_MIXER, type: 6, value: 10}
    """
    expect_type(params, ParamSet, "params", "a ParamSet")
    if len(params) == 0:
        return "[]\n"
    out: list[str] = []
    for name in sorted(params.data):
        code = params.type_codes.get(name)
        kind = KIND_OF_CODE.get(code) if code is not None else None
        if code is None or kind is None:
            raise ParamError(f"{name}: type code {code!r} is not 6 (INT32) or 9 (REAL32)")
        try:
            value = coerce_value(kind, params.data[name])
        except ParamError as exc:
            raise ParamError(f"{name}: {exc}") from None
        text = str(value) if kind == "int" else _real32_as_read(params, name, float(value))
        out.append(f"- {{name: {_yaml_name(name)}, type: {code}, value: {text}}}\n")
    return "".join(out)


#: A value text kept as it was read: a plain decimal number (no sign of zero to lose, no
#: hexadecimal, infinity or YAML tag).
_PLAIN_NUMBER = re.compile(r"-?(0|[1-9][0-9]*)(\.[0-9]+)?([eE][-+]?[0-9]+)?")


def _real32_as_read(params: ParamSet, name: str, x: float) -> str:
    """The text the file gave for ``name`` when it still reads back to the same float32 (an
    unchanged value keeps its bytes), else :func:`real32_text`."""
    text = params.texts.get(name)
    if text is None or _PLAIN_NUMBER.fullmatch(text) is None or float(text) == 0.0:
        return real32_text(x)
    return text if np.float32(float(text)) == np.float32(x) else real32_text(x)


def real32_text(x: float) -> str:
    """The shortest text that reads back (through a double, as rosflight_io reads it) as the
    float32 nearest ``x``: ``0.15``, ``25``, ``-11731.264``, ``1e+20``, ``1e-05``.

    A zero of either sign is ``0``: the firmware computes the same with both.

    Parameters
    ----------
    x
        A finite number; it is rounded to float32 first.

    Returns
    -------
    str
        Python's float notation of the shortest decimal, without a trailing ``.0``.

    Raises
    ------
    ParamError
        ``x`` is not finite or does not fit in float32.

    Examples
    --------
    >>> real32_text(0.15000000596046448), real32_text(16.8), real32_text(-0.0), real32_text(1e20)
    ('0.15', '16.8', '0', '1e+20')
    """
    value = float(x)
    with np.errstate(over="ignore"):
        single = np.float32(value)
    if not math.isfinite(float(single)):
        raise ParamError(f"not a finite number that fits in float32: {value!r}")
    if single == 0.0:
        return "0"
    target = float(single)
    shortest = np.format_float_scientific(single, unique=True, trim="-")
    text = repr(float(shortest))  # at most 9 digits: the double's repr is the same decimal
    if float(np.float32(float(text))) != target:  # pragma: no cover - Dragon4 is exact
        text = repr(target)
    return text[:-2] if text.endswith(".0") else text


def _yaml_name(name: str) -> str:
    """``name`` as a YAML flow scalar: plain when it reads back as that string, else quoted."""
    if _PLAIN_NAME_RE.fullmatch(name) and (
        _resolve_plain(ScalarNode, name, (True, False)) == STR_TAG
    ):
        return name
    quoted: str = yaml.safe_dump(name, default_style='"', width=2**31 - 1)
    return quoted.rstrip("\n")


def save_params(params: ParamSet, path: str | os.PathLike[str], *, force: bool = False) -> None:
    """Write ``params`` to ``path`` in the saver's style (:func:`dumps_params`), atomically.

    Parameters
    ----------
    params
        The parameters to write.
    path
        The file to write.
    force
        Replace ``path`` if it exists.

    Raises
    ------
    OutputExistsError
        ``path`` exists and ``force`` is false.
    ParamError
        A value does not fit its type code (nothing is written).
    OSError
        The file cannot be written.
    """
    write_text_atomic(path, dumps_params(params), force=force)
