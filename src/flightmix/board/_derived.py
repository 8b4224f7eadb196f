"""The mixer entries the firmware computes for itself at every boot, and how to compare them.

At boot (and whenever the mixer selection changes) the firmware's ``Mixer::init_mixing``
(rosflight_firmware e8cf6a0f, ``src/mixer.cpp``) rewrites parts of the matrix from its canned
tables, whatever was stored:

* a canned multirotor ``PRIMARY_MIXER`` (0..8): every ``PRI_MIXER_<r>_<c>`` is the pseudo-inverse
  of the canned table, computed by the board's own float32 SVD (``Mixer::invert_mixer``);
* a canned ``SECONDARY_MIXER`` (0..10; the firmware inverts a canned secondary always, fixed-wing
  tables included): every ``SEC_MIXER_<r>_<c>`` likewise;
* an invalid ``SECONDARY_MIXER`` (not 0..11) under a canned multirotor primary: every
  ``SEC_MIXER_<r>_<c>`` is a copy of that inverted primary.

Those entries are *computed* on the board, so their last bits depend on the board's arithmetic:
flightmix's :func:`~flightmix.firmware.canned_mixer` reproduces the x86-64 build, but the
STM32H7 build contracts the inversion into fused multiply-adds. :func:`boot_derived` names them
with the value flightmix computes; a board value within :data:`TOLERANCE` of it is what the
board derived, not a change. Everything else the boot rewrites (the header of a canned primary,
the fixed-wing tables, a copy of custom values) is copied exactly and compared exactly.

>>> from flightmix.params import SCHEMA
>>> state = {n: s.default for n, s in SCHEMA.items()} | {"PRIMARY_MIXER": 2}
>>> d = boot_derived(state)
>>> len(d), d["PRI_MIXER_2_0"].selector, d["SEC_MIXER_2_0"].mixer_id
(200, 'PRIMARY_MIXER', 2)
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from flightmix.firmware import (
    CUSTOM_MIXER_ID,
    FIRMWARE_NAMES,
    FIXED_WING_IDS,
    REINIT_PARAMS,
    canned_mixer,
    same_value,
    secondary_valid,
)
from flightmix.params import N_INPUTS, N_MIXER_OUTPUTS, ParamValue, mixer_param

__all__ = [
    "TOLERANCE",
    "BoardDerived",
    "Derivation",
    "Reconciled",
    "after_load_selection",
    "board_derived",
    "boot_derived",
    "derived_lines",
    "reconcile",
    "tolerant_entries",
]

#: Largest difference (absolute, in the entry's own units: throttle fraction per unit input)
#: between a board's own derivation of an entry and flightmix's that is not a change.
TOLERANCE = 1e-6


@dataclass(frozen=True)
class Derivation:
    """One entry the firmware computes at boot: its name, the value flightmix computes for it,
    and the selection it comes from (``"PRIMARY_MIXER"`` or ``"SECONDARY_MIXER"``, mixer id)."""

    name: str
    value: float
    selector: str
    mixer_id: int

    def close(self, value: ParamValue) -> bool:
        """Whether ``value`` is this entry as some board derives it (within :data:`TOLERANCE`)."""
        return isinstance(value, float | int) and abs(float(value) - self.value) <= TOLERANCE


def boot_derived(state: Mapping[str, ParamValue]) -> dict[str, Derivation]:
    """The matrix entries the firmware computes at boot under the selection in ``state``.

    Parameters
    ----------
    state
        At least ``PRIMARY_MIXER`` and ``SECONDARY_MIXER`` (ints, as the board holds them).

    Returns
    -------
    dict
        name -> :class:`Derivation`, for every computed entry (zeros included: the firmware
        writes all 100 entries of a matrix it computes).
    """
    out: dict[str, Derivation] = {}
    primary = int(state["PRIMARY_MIXER"])
    secondary = int(state["SECONDARY_MIXER"])
    canned_primary = 0 <= primary < CUSTOM_MIXER_ID and primary not in FIXED_WING_IDS
    if canned_primary:
        matrix = canned_mixer(primary).matrix
        for r in range(N_INPUTS):
            for c in range(N_MIXER_OUTPUTS):
                name = mixer_param("PRI", r, c)
                out[name] = Derivation(name, float(matrix[r, c]), "PRIMARY_MIXER", primary)
    if secondary_valid(state) and secondary != CUSTOM_MIXER_ID:
        matrix = canned_mixer(secondary, as_secondary=True).matrix
        selector, mixer_id = "SECONDARY_MIXER", secondary
    elif not secondary_valid(state) and canned_primary:
        matrix = canned_mixer(primary).matrix
        selector, mixer_id = "PRIMARY_MIXER", primary
    else:
        return out
    for r in range(N_INPUTS):
        for c in range(N_MIXER_OUTPUTS):
            d = Derivation(mixer_param("SEC", r, c), float(matrix[r, c]), selector, mixer_id)
            out[d.name] = d
    return out


@dataclass(frozen=True)
class BoardDerived:
    """An entry of the file the board derived itself, holding a value other than the file's
    (within :data:`TOLERANCE` of flightmix's derivation)."""

    derivation: Derivation
    board: float
    file: float

    def to_json(self) -> dict[str, Any]:
        d = self.derivation
        return {
            "name": d.name,
            "board": self.board,
            "file": self.file,
            "flightmix": d.value,
            "selector": d.selector,
            "mixer_id": d.mixer_id,
        }


def after_load_selection(
    board: Mapping[str, ParamValue], file: Mapping[str, ParamValue]
) -> dict[str, ParamValue]:
    """The selection parameters the board holds after loading ``file`` onto ``board``."""
    return {n: file.get(n, board[n]) for n in ("PRIMARY_MIXER", "SECONDARY_MIXER")}


def tolerant_entries(
    file: Mapping[str, ParamValue], derived: Mapping[str, Derivation]
) -> dict[str, Derivation]:
    """The entries of ``file`` the board computes itself (``derived``, from :func:`boot_derived`)
    whose file value is within :data:`TOLERANCE` of flightmix's derivation: for those, any value
    within :data:`TOLERANCE` is what the file asks for."""
    return {n: derived[n] for n, v in file.items() if n in derived and derived[n].close(v)}


def board_derived(
    board: Mapping[str, ParamValue],
    file: Mapping[str, ParamValue],
    tolerant: Mapping[str, Derivation],
) -> tuple[BoardDerived, ...]:
    """The ``tolerant`` entries whose board value is within :data:`TOLERANCE` but not the file's
    value (in the file's order)."""
    return tuple(
        BoardDerived(d, float(board[n]), float(file[n]))
        for n, d in tolerant.items()
        if n in board and d.close(board[n]) and not same_value(board[n], file[n])
    )


@dataclass(frozen=True)
class Reconciled:
    """A file made comparable with a board (:func:`reconcile`).

    Attributes
    ----------
    values
        The file's values, with the entries the board derives itself as the board will hold them.
    tolerant
        The file's computed entries within :data:`TOLERANCE` of flightmix's derivation (any
        value within :data:`TOLERANCE` of it confirms them).
    notes
        Those where the board's value stands for the file's (:class:`BoardDerived`).
    not_lasting
        The file's computed entries further than :data:`TOLERANCE` from the derivation, with the
        file's value: the board replaces them at its next boot.
    """

    values: dict[str, ParamValue]
    tolerant: dict[str, Derivation]
    notes: tuple[BoardDerived, ...]
    not_lasting: tuple[tuple[Derivation, float], ...]


def reconcile(board: Mapping[str, ParamValue], file: Mapping[str, ParamValue]) -> Reconciled:
    """``file`` with the entries the board derives itself made what the board will hold.

    For every computed entry (:func:`boot_derived` under the selection after the load) whose
    file value is within :data:`TOLERANCE` of flightmix's derivation (:func:`tolerant_entries`):
    when the load re-initialises the mixer (a selection parameter changes), the value becomes
    flightmix's derivation (the board computes its own; a read-back allows :data:`TOLERANCE`);
    otherwise, when the board's value is also within :data:`TOLERANCE`, it becomes the board's
    value (not a change). A file value further than :data:`TOLERANCE` from the derivation, and a
    board value further than that, stay as they are: real differences, reported as such.
    """
    derived = boot_derived({**board, **after_load_selection(board, file)})
    tolerant = tolerant_entries(file, derived)
    not_lasting = tuple(
        (derived[n], float(v)) for n, v in file.items() if n in derived and n not in tolerant
    )
    reinit = any(n in file and not same_value(file[n], board[n]) for n in REINIT_PARAMS)
    out = dict(file)
    notes: tuple[BoardDerived, ...] = ()
    if reinit:
        out.update({n: d.value for n, d in tolerant.items()})
    else:
        notes = board_derived(board, file, tolerant)
        out.update({n.derivation.name: n.board for n in notes})
    return Reconciled(out, tolerant, notes, not_lasting)


def derived_lines(notes: tuple[BoardDerived, ...]) -> list[str]:
    """One line per selection saying which entries the board derived and how far they are from
    the file's values."""
    groups: dict[tuple[str, int], list[BoardDerived]] = {}
    for n in notes:
        groups.setdefault((n.derivation.selector, n.derivation.mixer_id), []).append(n)
    lines = []
    for (selector, mixer_id), items in groups.items():
        worst = max(abs(n.board - n.file) for n in items)
        first = items[0]
        count = f"{len(items)} {'entry' if len(items) == 1 else 'entries'}"
        lines.append(
            f"{count} derived by the board itself at boot from {selector} = {mixer_id} "
            f"({FIRMWARE_NAMES[mixer_id]}), e.g. {first.derivation.name} {first.board:.9g} on the "
            f"board, {first.file:.9g} in the file: the last bits of its own inversion, at most "
            f"{worst:.2g} from the file's (tolerance {TOLERANCE:g}), not a change"
        )
    return lines
