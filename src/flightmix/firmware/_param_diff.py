"""What loading a parameter file onto a board changes: the one comparison of flightmix.

Loading a file changes only the names it holds, but the board reacts to some sets on its own
(:mod:`flightmix.firmware._param_effects`): a ``PRI_MIXER_<r>_<c>`` is mirrored into
``SEC_MIXER_<r>_<c>`` while the secondary mixer is invalid, and a (re)selected canned
``PRIMARY_MIXER`` overwrites the header and the whole matrix. :func:`plan_load` gives the sets a
careful loader sends, in an order that survives those side effects (mixer selection, header,
primary entries, secondary entries, everything else, ``SYS_ID`` last), and the board they leave;
:func:`diff_params` compares that board with the one before, parameter by parameter, with the
mixer changes summarised. ``flightmix diff`` and ``flightmix board push/diff`` both use it.

>>> from flightmix.params import ParamSet
>>> board = ParamSet.defaults()
>>> d = diff_params(board, ParamSet.from_mapping({"PRI_MIXER_2_5": 0.5}))
>>> [(c.name, c.after, c.cause) for c in d.changes]
[('PRI_MIXER_2_5', 0.5, None), ('SEC_MIXER_2_5', 0.5, 'mirror of PRI_MIXER_2_5')]
>>> d.mixer.primary_matrix.outputs, d.mixer.primary_matrix.axes
((5,), ('Fz',))
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from flightmix.firmware._param_effects import apply_set, full_state, same_value
from flightmix.firmware._tables import INPUT_LABELS
from flightmix.params import (
    KIND_OF_CODE,
    N_MIXER_OUTPUTS,
    SCHEMA,
    ParamSet,
    ParamValue,
    output_type_param,
    pwm_rate_param,
)

__all__ = [
    "LoadPlan",
    "MatrixChange",
    "MixerSummary",
    "ParamChange",
    "ParamDiff",
    "SetStep",
    "diff_params",
    "format_value",
    "plan_load",
    "push_order",
]

#: Selection parameters, set first (each re-initialises the mixer), secondary before primary.
_SELECTION = ("SECONDARY_MIXER", "PRIMARY_MIXER", "USE_MOTOR_PARAM", "RC_F_AXIS", "FIXED_WING")
_ENTRY = re.compile(r"(PRI|SEC)_MIXER_([0-9])_([0-9])")
_HEADER = re.compile(r"PRI_MIXER_(OUT|PWM)_([0-9])")
#: Rounds of :func:`plan_load` before it gives up on values the side effects keep undoing.
_MAX_ROUNDS = 3


def push_order(name: str) -> tuple[int, int, str]:
    """Sort key of ``name`` in a push: selection, header, primary entries, secondary entries,
    everything else in firmware index order, ``SYS_ID`` last (it changes whom the board obeys).

    >>> sorted(["SYS_ID", "SEC_MIXER_0_0", "PRI_MIXER_0_0", "PRIMARY_MIXER", "PROP_CT"],
    ...        key=push_order)
    ['PRIMARY_MIXER', 'PRI_MIXER_0_0', 'SEC_MIXER_0_0', 'PROP_CT', 'SYS_ID']
    """
    if name in _SELECTION:
        return (0, _SELECTION.index(name), name)
    if _HEADER.fullmatch(name):
        return (1, SCHEMA[name].id, name)
    m = _ENTRY.fullmatch(name)
    if m is not None:
        return (2 if m.group(1) == "PRI" else 3, SCHEMA[name].id, name)
    if name == "SYS_ID":
        return (5, 0, name)
    spec = SCHEMA.get(name)
    return (4, spec.id if spec is not None else len(SCHEMA), name)


@dataclass(frozen=True)
class SetStep:
    """One ``PARAM_SET`` of a load: the value sent and every change the board makes for it
    (side effects first, the parameter itself last, as the board echoes them)."""

    name: str
    value: ParamValue
    changes: tuple[tuple[str, ParamValue], ...]


@dataclass(frozen=True)
class LoadPlan:
    """The sets that load a file onto a board, and the board they leave.

    Attributes
    ----------
    steps
        The sets, in order.
    final
        Every parameter of the board after the sets.
    not_on_board
        Names in the file that the board does not have (nothing can be sent for them).
    unreachable
        Names whose file value the board's side effects undo (empty for files flightmix writes).
    """

    steps: tuple[SetStep, ...]
    final: Mapping[str, ParamValue]
    not_on_board: tuple[str, ...]
    unreachable: tuple[str, ...]


def plan_load(board: Mapping[str, ParamValue], file: Mapping[str, ParamValue]) -> LoadPlan:
    """The sets that make ``board`` hold every value of ``file``, in :func:`push_order`.

    Only values that differ (as the board compares, :func:`~flightmix.firmware._param_effects.
    same_value`) are sent; a value a side effect changed back is sent again.

    Parameters
    ----------
    board
        What the board holds (names it lacks take the firmware default).
    file
        The values to load.
    """
    state: dict[str, ParamValue] = {**full_state(board), **board}
    targets = {n: v for n, v in file.items() if n in state}
    order = sorted(targets, key=push_order)
    steps: list[SetStep] = []
    for _ in range(_MAX_ROUNDS):
        for name in order:
            if not same_value(state[name], targets[name]):
                changes = apply_set(state, name, targets[name])
                steps.append(SetStep(name, targets[name], tuple(changes)))
        if all(same_value(state[n], targets[n]) for n in order):
            break
    return LoadPlan(
        tuple(steps),
        state,
        tuple(n for n in file if n not in state),
        tuple(n for n in order if not same_value(state[n], targets[n])),
    )


@dataclass(frozen=True)
class ParamChange:
    """One parameter that a load changes: ``cause`` is ``None`` for a value of the file, else
    the side effect that changed it (``"mirror of PRI_MIXER_2_5"``)."""

    name: str
    before: ParamValue
    after: ParamValue
    cause: str | None

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "before": self.before, "after": self.after, "cause": self.cause}


@dataclass(frozen=True)
class MatrixChange:
    """Which outputs (columns) and axes (rows, :data:`INPUT_LABELS`) of a matrix change."""

    outputs: tuple[int, ...]
    axes: tuple[str, ...]
    entries: int

    def to_json(self) -> dict[str, Any]:
        return {"outputs": list(self.outputs), "axes": list(self.axes), "entries": self.entries}


@dataclass(frozen=True)
class MixerSummary:
    """The mixer part of a diff: selections before -> after (``None``: unchanged), outputs
    whose header (type or PWM rate) changes, and the matrix changes (``None``: unchanged)."""

    primary: tuple[int, int] | None
    secondary: tuple[int, int] | None
    header_outputs: tuple[int, ...]
    primary_matrix: MatrixChange | None
    secondary_matrix: MatrixChange | None

    @property
    def changed(self) -> bool:
        return bool(
            self.primary or self.secondary or self.header_outputs or self.primary_matrix
        ) or (self.secondary_matrix is not None)

    def to_json(self) -> dict[str, Any]:
        return {
            "primary_mixer": None if self.primary is None else list(self.primary),
            "secondary_mixer": None if self.secondary is None else list(self.secondary),
            "header_outputs": list(self.header_outputs),
            "primary_matrix": None
            if self.primary_matrix is None
            else self.primary_matrix.to_json(),
            "secondary_matrix": None
            if self.secondary_matrix is None
            else self.secondary_matrix.to_json(),
        }

    def lines(self) -> list[str]:
        """The summary as short sentences, for text output."""
        out = []
        if self.primary is not None:
            out.append(f"PRIMARY_MIXER {self.primary[0]} -> {self.primary[1]}")
        if self.secondary is not None:
            out.append(f"SECONDARY_MIXER {self.secondary[0]} -> {self.secondary[1]}")
        if self.header_outputs:
            out.append(f"header (type/PWM) of outputs {_ints(self.header_outputs)}")
        for label, m in (("primary", self.primary_matrix), ("secondary", self.secondary_matrix)):
            if m is not None:
                out.append(
                    f"{label} matrix: {m.entries} entries, outputs {_ints(m.outputs)}, "
                    f"axes {', '.join(m.axes)}"
                )
        return out


def _ints(values: tuple[int, ...]) -> str:
    return ", ".join(str(v) for v in values)


@dataclass(frozen=True)
class ParamDiff:
    """What loading a file onto a board changes (:func:`diff_params`).

    Attributes
    ----------
    changes
        Every parameter whose value changes, in firmware index order.
    not_on_board
        Names in the file the board does not have (a loader cannot set them).
    unreachable
        Names whose file value the board's own side effects undo.
    mixer
        The mixer changes summarised.
    """

    changes: tuple[ParamChange, ...]
    not_on_board: tuple[str, ...]
    unreachable: tuple[str, ...]
    mixer: MixerSummary

    @property
    def same(self) -> bool:
        """Nothing changes and every name of the file is on the board."""
        return not self.changes and not self.not_on_board and not self.unreachable

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix diff --json``)."""
        return {
            "same": self.same,
            "changes": [c.to_json() for c in self.changes],
            "not_on_board": list(self.not_on_board),
            "unreachable": list(self.unreachable),
            "mixer": self.mixer.to_json(),
        }


def diff_params(board: ParamSet | Mapping[str, ParamValue], file: ParamSet) -> ParamDiff:
    """What loading ``file`` onto a board that holds ``board`` changes.

    Parameters
    ----------
    board
        What the board holds, e.g. a file saved from it (absent names: firmware defaults).
    file
        The file to load.

    Returns
    -------
    ParamDiff
        The changes, parameter by parameter, with the mixer summarised.
    """
    before = {**full_state(board), **dict(board)}
    plan = plan_load(before, dict(file))
    causes: dict[str, str | None] = {}
    for step in plan.steps:
        for name, _ in step.changes:
            if name == step.name or name in file:
                causes[name] = None
            else:
                causes[name] = _cause(name, step)
    changes = [
        ParamChange(n, before[n], plan.final[n], causes.get(n))
        for n in before
        if not same_value(before[n], plan.final[n])
    ]
    changes.sort(key=lambda c: (SCHEMA[c.name].id if c.name in SCHEMA else len(SCHEMA), c.name))
    return ParamDiff(
        tuple(changes),
        plan.not_on_board,
        plan.unreachable,
        _mixer_summary(before, plan.final),
    )


def _cause(name: str, step: SetStep) -> str:
    m = _ENTRY.fullmatch(step.name)
    if m is not None and name == f"SEC_MIXER_{m.group(2)}_{m.group(3)}":
        return f"mirror of {step.name}"
    return f"{step.name} = {format_value(step.value)} re-initialises the mixer"


def _mixer_summary(
    before: Mapping[str, ParamValue], after: Mapping[str, ParamValue]
) -> MixerSummary:
    def pair(name: str) -> tuple[int, int] | None:
        a, b = int(before[name]), int(after[name])
        return None if a == b else (a, b)

    header = tuple(
        i
        for i in range(N_MIXER_OUTPUTS)
        if any(
            not same_value(before[n], after[n]) for n in (output_type_param(i), pwm_rate_param(i))
        )
    )
    return MixerSummary(
        pair("PRIMARY_MIXER"),
        pair("SECONDARY_MIXER"),
        header,
        _matrix_change("PRI", before, after),
        _matrix_change("SEC", before, after),
    )


def _matrix_change(
    prefix: str, before: Mapping[str, ParamValue], after: Mapping[str, ParamValue]
) -> MatrixChange | None:
    rows: set[int] = set()
    cols: set[int] = set()
    n = 0
    for name in before:
        m = _ENTRY.fullmatch(name)
        if m is None or m.group(1) != prefix or same_value(before[name], after[name]):
            continue
        rows.add(int(m.group(2)))
        cols.add(int(m.group(3)))
        n += 1
    if n == 0:
        return None
    return MatrixChange(tuple(sorted(cols)), tuple(INPUT_LABELS[r] for r in sorted(rows)), n)


def format_value(value: ParamValue, type_code: int | None = None) -> str:
    """A value as the shortest text that reads back as the same int32 or float32.

    >>> format_value(0.15000000596046448), format_value(3), format_value(25.0)
    ('0.15', '3', '25')
    """
    kind = KIND_OF_CODE.get(type_code) if type_code is not None else None
    if isinstance(value, int) and kind != "float":
        return str(value)
    text = str(np.float32(value))
    return text[:-2] if text.endswith(".0") else text
