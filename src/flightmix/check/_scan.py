"""A lenient reading of a parameter file: what rosflight_io would load, and every silent skip.

:func:`flightmix.params.load_params` refuses a file with a duplicate, a wrong type code or a value
that does not fit (it reads files for the mixer, which must be exact). rosflight_io's
``param_load_from_file`` instead silently skips entries whose name the board does not have or
whose type differs from the board's, and lets a later duplicate win. :func:`scan_text` reads the
YAML nodes itself, reports each of those as a :class:`~flightmix.check.Finding` with its
line, and builds the :class:`~flightmix.ParamSet` of the entries the board would accept.

Only a file that is not a parameter list at all (malformed YAML, a top level that is not a list,
a list with no ``{name, type, value}`` entry) is bad input: :class:`CheckInputError`.

>>> result = scan_text("- {name: PRIMARY_MIXER, type: 9, value: 2}\\n"
...                    "- {name: MIXR, type: 6, value: 2}\\n", "p.yaml")
>>> [(f.rule, f.line) for f in result.findings]
[('param-type-mismatch', 1), ('param-unknown', 2)]
>>> dict(result.params)
{}
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field

from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from flightmix.check._findings import Finding, make
from flightmix.errors import CheckInputError as CheckInputError  # re-exported (old import path)
from flightmix.errors import expect_type, located
from flightmix.params import (
    MAX_NAME_LENGTH,
    SCHEMA,
    Entry,
    ParamSet,
    ParamValue,
    compose_entries,
    read_entry,
)
from flightmix.textio import clip, close_matches, read_text
from flightmix.yamlnodes import describe, node_line

#: Names of ROSflight 1.x (pre-2.0) parameters that the 2.0 board does not have, with what
#: replaced them (``None``: removed).
LEGACY_NAMES: Mapping[str, str | None] = {
    "MIXER": "PRIMARY_MIXER",
    "MOTOR_MIN_PWM": None,
    "MOTOR_MAX_PWM": None,
    "MOTOR_PWM_UPDATE": "PRI_MIXER_PWM_0..9",
    "AIL_REV": "REV_AILERON",
    "ELEVATOR_REV": "REV_ELEVATOR",
    "RUDDER_REV": "REV_RUDDER",
    "CAL_GYRO_ARM": "ARM_CAL_GYRO",
    "ARM_THRESHOLD": "RC_ARM_THRESHOLD",
    "OVRD_LAG_TIME": "RC_OVRD_LAG_T",
    "MIN_CUSTOM_THR": "TAKE_MIN_THR",
    "FILTER_INIT_T": "FILT_INIT_T",
    "FILTER_KI": "FILT_KI",
    "FILTER_USE_ACC": "FILT_USE_ACC",
    "FILTER_QUAD_INT": "FILT_QUAD_INT",
    "FILTER_MAT_EXP": "FILT_MAT_EXP",
}
#: Stream-rate parameters of 1.x (``STRM_*``) were removed in 2.0.
_LEGACY_PREFIXES = ("STRM_",)
_REMOVED_WHY: Mapping[str, str] = {
    "MOTOR_MIN_PWM": "2.0 always drives motors from 1000 to 2000 us; calibrate the ESCs to it",
    "MOTOR_MAX_PWM": "2.0 always drives motors from 1000 to 2000 us; calibrate the ESCs to it",
}

_MATRIX_RE = re.compile(r"(PRI|SEC)_MIXER_[0-9]_[0-9]")
_TYPE_NAMES = {6: "INT32", 9: "REAL32"}


@dataclass(frozen=True)
class ScanResult:
    """What :func:`scan_text` found.

    Attributes
    ----------
    params
        The entries the board would accept (last one wins), with ``source`` and ``lines``.
    findings
        Problems with single entries: unknown and legacy names, names too long, wrong type
        codes, values that do not fit, malformed entries, duplicates, non-finite matrix entries.
    names
        Every name given in the file (accepted or not), for rules that ask "is it in the file".
    """

    params: ParamSet
    findings: tuple[Finding, ...]
    names: frozenset[str] = field(default_factory=frozenset)


def scan_file(path: str | os.PathLike[str]) -> ScanResult:
    """Read the parameter file at ``path`` leniently (see :func:`scan_text`).

    Raises
    ------
    CheckInputError
        The file cannot be read, is not UTF-8, is malformed YAML or is not a parameter list.
    """
    source, text = read_text(path, CheckInputError)
    return scan_text(text, source)


def scan_text(text: str, source: str = "<string>") -> ScanResult:
    """Read a parameter file from ``text`` as rosflight_io would, reporting what it skips.

    Parameters
    ----------
    text
        The file contents.
    source
        The file name, for messages and for the result's ``source``.

    Returns
    -------
    ScanResult
        The accepted parameters and the findings about single entries.

    Raises
    ------
    CheckInputError
        Malformed YAML, a top level that is not a list, or a non-empty list none of whose
        entries is a mapping with a name.
    """
    expect_type(text, str, "text", "the text of a parameter file (str)")
    root = compose_entries(text, source, CheckInputError)
    if root is None:
        return ScanResult(ParamSet({}, {}, source, {}), (), frozenset())
    if not isinstance(root, SequenceNode):
        raise CheckInputError(
            located(
                source,
                node_line(root),
                "not a parameter file: expected a list of {name, type, value} entries",
            )
        )
    entries = root.value
    if entries and not any(_looks_like_entry(e) for e in entries):
        raise CheckInputError(
            located(
                source,
                node_line(root),
                "not a parameter file: no entry is a {name, type, value} mapping",
            )
        )
    scanner = EntryChecker(source)
    for index, entry in enumerate(entries):
        scanner.entry(index, entry)
    return scanner.result()


#: The most names of one file that get a "did you mean" suggestion.
MAX_HINTED_NAMES = 100


def close_names(name: str, n: int = 3) -> list[str]:
    """Board parameter names closest to ``name`` (for "did you mean").

    >>> close_names("PRIMARY_MIXR")
    ['PRIMARY_MIXER']
    """
    return close_matches(name, SCHEMA, n=n, cutoff=0.7, upper=True)


class EntryChecker:
    """Walks the entries of one file, collecting findings and the accepted values."""

    def __init__(self, source: str) -> None:
        self.source = source
        self.findings: list[Finding] = []
        self.data: dict[str, ParamValue] = {}
        self.codes: dict[str, int] = {}
        self.lines: dict[str, int] = {}
        self.seen: dict[str, list[tuple[int, str]]] = {}
        self._hints_left = MAX_HINTED_NAMES

    def hints(self, name: str) -> list[str]:
        """:func:`close_names` of ``name``, for the first :data:`MAX_HINTED_NAMES` names of
        the file that need one (a file of 20,000 unknown names is not searched 20,000 times)."""
        if self._hints_left <= 0:
            return []
        self._hints_left -= 1
        return close_names(name)

    def add(self, rule: str, message: str, fix: str, name: str | None, line: int | None) -> None:
        """Record a finding of ``rule`` about ``name`` at ``line``."""
        self.findings.append(make(rule, message, fix, [name] if name else [], line=line))

    def entry(self, index: int, node: Node) -> None:
        """Report what is wrong with list item ``index`` (its ``node``), or accept its value."""
        self.read(read_entry(index, node))

    def read(self, entry: Entry) -> None:
        """Report what is wrong with one entry of the grammar, or accept its value."""
        line = entry.line
        where = f"entry {entry.index + 1}"
        if not entry.is_mapping:
            self.add(
                "param-bad-entry",
                f"{where} is {describe(entry.node, empty='nothing')}, "
                "not a {name, type, value} mapping: rosflight_io cannot load it",
                "write it as - {name: NAME, type: 6 or 9, value: VALUE}",
                None,
                line,
            )
            return
        name = entry.name_text
        missing = entry.missing
        extra = [
            k.text if k.text is not None else describe(k.node, empty="nothing") for k in entry.extra
        ]
        if not name or missing or extra:
            label = name or where
            problems = []
            if missing:
                problems.append("no " + ", ".join(missing))
            if extra:
                problems.append("extra key " + ", ".join(repr(e) for e in extra))
            if "name" in entry.fields and name is None:
                problems.append("the name is not text")
            self.add(
                "param-bad-entry",
                f"{label}: {'; '.join(problems)}: rosflight_io cannot load this entry",
                "give exactly the keys name, type and value",
                name,
                line,
            )
            return
        self._named(entry, name)

    def _named(self, entry: Entry, name: str) -> None:
        line = entry.line
        value_text = entry.value_text
        self.seen.setdefault(name, []).append((line, value_text if value_text is not None else "?"))
        spec = SCHEMA.get(name)
        if spec is None:
            self.unknown_or_long(name, line)
            return
        type_node = entry.fields["type"]
        if entry.code is None:
            type_text = type_node.value if isinstance(type_node, ScalarNode) else None
            self.add(
                "param-bad-entry",
                f"{name}: type {type_text or describe(type_node, empty='nothing')!s} "
                "is not a number: rosflight_io cannot load this entry",
                f"set type: {spec.type_code} ({_TYPE_NAMES[spec.type_code]})",
                name,
                line,
            )
            return
        if entry.code != spec.type_code:
            self.type_mismatch(name, entry.code, line)
            return
        if entry.problem is not None:
            self._bad_value(entry, name, spec.kind)
            return
        assert entry.value is not None
        self.data[name] = entry.value
        self.codes[name] = entry.code
        self.lines[name] = line

    def unknown_or_long(self, name: str, line: int | None) -> None:
        """Report a name the board does not have: too long, pre-2.0, or unknown."""
        if len(name) > MAX_NAME_LENGTH:
            hint = self.hints(name[:MAX_NAME_LENGTH])
            also = f" (did you mean {' or '.join(hint)}?)" if hint else ""
            self.add(
                "param-name-too-long",
                f"{name} has {len(name)} characters, the board's names at most "
                f"{MAX_NAME_LENGTH}: rosflight_io skips it{also}",
                f"use the board's name{'' if not hint else ' ' + hint[0]}",
                name,
                line,
            )
            return
        replacement: str | None
        if name in LEGACY_NAMES or name.startswith(_LEGACY_PREFIXES):
            replacement = LEGACY_NAMES.get(name)
            if replacement is not None:
                fix = f"use {replacement}"
                what = f"its 2.0 name is {replacement}"
            else:
                why = _REMOVED_WHY.get(name, "it was removed")
                fix = "remove the entry"
                what = why
            self.add(
                "param-legacy-name",
                f"{name} is a ROSflight 1.x name the 2.0 board does not have ({what}): "
                "rosflight_io skips it without a word",
                fix,
                name,
                line,
            )
            return
        hint = self.hints(name)
        also = f" (did you mean {' or '.join(hint)}?)" if hint else ""
        self.add(
            "param-unknown",
            f"{name}: the board has no parameter of that name{also}: "
            "rosflight_io skips it without a word",
            f"rename it to {hint[0]}" if hint else "remove it or use a board parameter name",
            name,
            line,
        )

    def type_mismatch(self, name: str, code: int, line: int | None) -> None:
        """Report an entry whose type code differs from the board's."""
        spec = SCHEMA[name]
        shown = f"{code} ({_TYPE_NAMES[code]})" if code in _TYPE_NAMES else str(code)
        self.add(
            "param-type-mismatch",
            f"{name} has type {shown} but the board stores it as {spec.type_code} "
            f"({_TYPE_NAMES[spec.type_code]}): rosflight_io skips it without a word",
            f"set type: {spec.type_code}",
            name,
            line,
        )

    def non_finite(self, name: str, text: str, line: int | None) -> None:
        """Report a NaN or infinite float value."""
        if _MATRIX_RE.fullmatch(name):
            self.add(
                "matrix-not-finite",
                f"{name} = {text}: every output this entry feeds becomes NaN or infinite "
                "(motors stop or run full)",
                "give a finite gain (0 if unused)",
                name,
                line,
            )
        else:
            self.add(
                "param-bad-value",
                f"{name} = {text}: the board needs a finite number",
                "give a finite number",
                name,
                line,
            )

    def _bad_value(self, entry: Entry, name: str, kind: str) -> None:
        """Report the value problem the grammar found with a board parameter's entry."""
        assert entry.problem is not None
        line = entry.line
        wanted = "an integer" if kind == "int" else "a number"
        if entry.problem.kind == "value-not-scalar":
            self.add(
                "param-bad-value",
                f"{name}: the value is {describe(entry.fields['value'], empty='nothing')}, "
                f"not {wanted}",
                f"give {wanted}",
                name,
                line,
            )
            return
        t = (entry.value_text or "").strip()
        if entry.problem.kind == "value-not-finite" and kind == "float":
            self.non_finite(name, t, line)
            return
        fits = "an integer that fits in int32" if kind == "int" else "a float32 number"
        self.add(
            "param-bad-value",
            f"{name} = {clip(t)!s} is not {fits}: rosflight_io cannot load it as the board's type",
            f"give {fits}",
            name,
            line,
        )

    def result(self) -> ScanResult:
        for name, seen in self.seen.items():
            if len(seen) < 2:
                continue
            at = ", ".join(f"{ln} ({v})" for ln, v in seen)
            last_line = seen[-1][0]
            wins = self.lines.get(name)
            if wins is None:
                outcome = "none of them is accepted"
            elif wins == last_line:
                outcome = f"the last, line {wins}, wins"
            else:
                outcome = f"line {wins} wins (the later ones are skipped)"
            self.findings.append(
                make(
                    "param-duplicate",
                    f"{name} is given {len(seen)} times, at lines {at}: rosflight_io applies "
                    f"them in order, so {outcome}",
                    "keep one entry",
                    [name],
                    line=seen[1][0],
                )
            )
        params = ParamSet(self.data, self.codes, self.source, self.lines)
        return ScanResult(params, tuple(self.findings), frozenset(self.seen))


def _looks_like_entry(node: Node) -> bool:
    if not isinstance(node, MappingNode):
        return False
    return any(isinstance(k, ScalarNode) and k.value == "name" for k, _ in node.value)
