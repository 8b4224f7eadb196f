"""Push a parameter file onto a board and prove it got there.

:func:`push_params`: pull the board, refuse while it is armed, name every parameter of the file
the board does not have or would not take (another type), plan the sets with
:func:`flightmix.firmware.plan_load` (only changes, in an order that survives the board's
side effects), send them group by group (mixer selection one at a time, then header and primary
entries, secondary entries, the rest, ``SYS_ID`` last), confirm every set by its echo or by
reading it back, re-pull everything and compare every value of the file, repair what differs,
and only then, if asked, send WRITE_PARAMS and wait for its acknowledgement.

Matrix entries the firmware computes itself at every boot (a canned primary's inverse, a canned
or mirrored secondary: :mod:`flightmix.board._derived`) are compared with flightmix's derivation
within :data:`~flightmix.board._derived.TOLERANCE`: a board whose arithmetic differs (the STM32H7
build) holds its own last bits, which are not a change and are said to be the board's; a file
value further than that from the derivation is set, but named as not lasting a restart.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from flightmix.board._derived import (
    BoardDerived,
    Derivation,
    board_derived,
    derived_lines,
    reconcile,
)
from flightmix.board._link import BoardLink, BoardParams, Progress
from flightmix.board._mavlink import CMD_WRITE_PARAMS, decode_value, encode_value
from flightmix.errors import BoardRefusedError
from flightmix.firmware import (
    ParamDiff,
    diff_params,
    format_value,
    plan_load,
    push_order,
    verified_equal,
)
from flightmix.params import ParamSet

#: Rounds of "re-pull, compare, set again" after the first pass.
REPAIR_ROUNDS = 2


@dataclass(frozen=True)
class Mismatch:
    """A value of the file the board does not hold after the push."""

    name: str
    wanted: int | float
    board: int | float | None

    def describe(self) -> str:
        got = "nothing" if self.board is None else format_value(self.board)
        return f"{self.name}: wanted {format_value(self.wanted)}, the board holds {got}"


@dataclass(frozen=True)
class PushReport:
    """What a push did (or, with ``dry_run``, would do)."""

    port: str
    sysid: int
    diff: ParamDiff
    sets: int
    not_on_board: tuple[str, ...]
    wrong_type: tuple[tuple[str, int, int], ...]
    skipped: tuple[str, ...] = ()
    mismatches: tuple[Mismatch, ...] = ()
    derived: tuple[BoardDerived, ...] = ()
    not_lasting: tuple[tuple[Derivation, float], ...] = ()
    board_count: int = 0
    dry_run: bool = False
    write_asked: bool = False
    written: bool | None = None
    write_error: str | None = None
    seconds: Mapping[str, float] = field(default_factory=dict)

    @property
    def verified(self) -> bool:
        """Every value of the file that can be set is on the board."""
        return not self.dry_run and not self.mismatches

    @property
    def ok(self) -> bool:
        """Verified, nothing of the file left out, and written when asked."""
        complete = not (self.not_on_board or self.wrong_type or self.skipped or self.not_lasting)
        written = not self.write_asked or bool(self.written)
        if self.dry_run:
            return complete
        return self.verified and complete and written

    @property
    def exit_code(self) -> int:
        return 0 if self.ok else 1

    def problems(self) -> list[str]:
        """One line per thing that is not as the file asks."""
        listed = f"not among the {self.board_count} it lists" if self.board_count else "not listed"
        out = [
            f"{n}: the board has no parameter named {n} ({listed}; a board is silent about "
            "unknown names): not set, not confirmed"
            for n in self.not_on_board
        ]
        out += [
            f"{n}: the file gives type {f} but the board stores type {b}; not set"
            for n, f, b in self.wrong_type
        ]
        out += [
            f"{n}: not a value the board would take (see flightmix check); not set"
            for n in self.skipped
        ]
        out += [m.describe() for m in self.mismatches]
        out += [
            f"{d.name}: the board computes this entry itself at every boot from {d.selector} = "
            f"{d.mixer_id} ({format_value(d.value)}); the file's {format_value(v)} will not last "
            "a restart (set PRIMARY_MIXER/SECONDARY_MIXER = 11 to keep custom values)"
            for d, v in self.not_lasting
        ]
        if self.write_error:
            out.append(self.write_error)
        return out

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix board push --json``)."""
        return {
            "port": self.port,
            "sysid": self.sysid,
            "dry_run": self.dry_run,
            "diff": self.diff.to_json(),
            "sets": self.sets,
            "verified": self.verified,
            "not_on_board": list(self.not_on_board),
            "wrong_type": [
                {"name": n, "file_type": f, "board_type": b} for n, f, b in self.wrong_type
            ],
            "skipped": list(self.skipped),
            "derived_by_board": [d.to_json() for d in self.derived],
            "not_lasting": [
                {"name": d.name, "file": v, "derived": d.value, "selector": d.selector}
                for d, v in self.not_lasting
            ],
            "mismatches": [
                {"name": m.name, "wanted": m.wanted, "board": m.board} for m in self.mismatches
            ],
            "write": {
                "asked": self.write_asked,
                "written": self.written,
                "error": self.write_error,
            },
            "ok": self.ok,
            "seconds": {k: round(v, 4) for k, v in self.seconds.items()},
        }

    def notes(self) -> list[str]:
        """Lines about entries the board derived itself (not problems)."""
        return derived_lines(self.derived)


@dataclass(frozen=True)
class BoardDiff:
    """What pushing a file onto a pulled board changes, and which entries of the file the board
    holds as its own derivation (within :data:`~flightmix.board._derived.TOLERANCE`)."""

    diff: ParamDiff
    derived: tuple[BoardDerived, ...]

    @property
    def same(self) -> bool:
        return self.diff.same

    def notes(self) -> list[str]:
        return derived_lines(self.derived)

    def to_json(self) -> dict[str, Any]:
        return {**self.diff.to_json(), "derived_by_board": [d.to_json() for d in self.derived]}


def board_diff(board: BoardParams, file: ParamSet) -> BoardDiff:
    """What pushing ``file`` onto the pulled ``board`` changes; entries the board computes itself
    at boot count as unchanged within :data:`~flightmix.board._derived.TOLERANCE`
    (:func:`~flightmix.board._derived.reconcile`)."""
    values = board.decoded()
    reconciled = reconcile(values, dict(file.items()))
    known = {n: v for n, v in reconciled.values.items() if n in file.type_codes}
    return BoardDiff(diff_params(values, ParamSet(known, dict(file.type_codes))), reconciled.notes)


def push_params(
    link: BoardLink,
    file: ParamSet,
    *,
    skipped: tuple[str, ...] = (),
    write: bool = False,
    dry_run: bool = False,
    progress: Progress | None = None,
) -> PushReport:
    """Push ``file`` over ``link`` (see the module docstring).

    Raises
    ------
    BoardRefusedError
        The board reports it is armed (nothing was sent).
    BoardLinkError
        The board does not answer.
    """
    t0 = time.perf_counter()
    board = link.pull(progress)
    sysid = link.connect()
    if not dry_run and link.wait_status():
        raise BoardRefusedError(
            f"{link.transport.name}: the board (system {sysid}) is armed; disarm it before pushing"
        )
    on_board = {p.name: p for p in board.values}
    not_on_board = tuple(n for n in file if n not in on_board)
    not_on_board += tuple(n for n in skipped if n not in on_board and n not in not_on_board)
    skipped = tuple(n for n in skipped if n in on_board)
    wrong_type = tuple(
        (n, file.type_codes[n], on_board[n].type_code)
        for n in file
        if n in on_board and file.type_codes.get(n) != on_board[n].type_code
    )
    bad = set(not_on_board) | {n for n, _, _ in wrong_type}
    # As the wire carries them: floats rounded to float32, ints as int32.
    targets = {
        n: decode_value(encode_value(v, on_board[n].type_code), on_board[n].type_code)
        for n, v in file.items()
        if n not in bad
    }
    values = board.decoded()
    wanted = dict(targets)
    reconciled = reconcile(values, wanted)
    targets, tolerant, not_lasting = reconciled.values, reconciled.tolerant, reconciled.not_lasting
    diff = diff_params(values, ParamSet({**targets}, {n: file.type_codes[n] for n in targets}))
    plan = plan_load(values, targets)
    common = {
        "port": link.transport.name,
        "sysid": sysid,
        "diff": diff,
        "sets": len(plan.steps),
        "not_on_board": not_on_board,
        "wrong_type": wrong_type,
        "skipped": skipped,
        "write_asked": write,
        "not_lasting": not_lasting,
        "board_count": len(board.values),
    }
    seconds = {"pull": time.perf_counter() - t0}
    if dry_run:
        return PushReport(
            **common,  # type: ignore[arg-type]
            dry_run=True,
            derived=reconciled.notes,
            seconds=seconds,
        )
    t0 = time.perf_counter()
    codes = {p.name: p.type_code for p in board.values}
    _send_plan(link, [(s.name, s.value) for s in plan.steps], codes)
    seconds["sets"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    final, mismatches = _verified(link, targets, tolerant, codes)
    seconds["verify"] = time.perf_counter() - t0
    written: bool | None = None
    write_error = None
    verified = not (not_on_board or wrong_type or skipped or mismatches)
    notes = board_derived(final, wanted, tolerant)
    if write:
        written, write_error = _write_to_flash(link, verified, len(not_lasting))
    return PushReport(
        **common,  # type: ignore[arg-type]
        mismatches=tuple(mismatches),
        derived=notes,
        written=written,
        write_error=write_error,
        seconds=seconds,
    )


def _verified(
    link: BoardLink,
    targets: Mapping[str, int | float],
    tolerant: Mapping[str, Derivation],
    codes: Mapping[str, int],
) -> tuple[dict[str, int | float], list[Mismatch]]:
    """The board's values after the sets, pulled again, and the targets they miss; a miss is
    set again (:data:`REPAIR_ROUNDS` times at most)."""
    mismatches: list[Mismatch] = []
    for round_ in range(REPAIR_ROUNDS + 1):
        final = link.pull().decoded()
        mismatches = [
            Mismatch(n, v, final.get(n))
            for n, v in targets.items()
            if n not in final
            or not (verified_equal(final[n], v) or (n in tolerant and tolerant[n].close(final[n])))
        ]
        if not mismatches or round_ == REPAIR_ROUNDS:
            break
        repair = plan_load(final, {m.name: m.wanted for m in mismatches})
        _send_plan(link, [(s.name, s.value) for s in repair.steps], codes)
    return final, mismatches


def _write_to_flash(
    link: BoardLink, verified: bool, not_lasting: int
) -> tuple[bool | None, str | None]:
    """``--write``: whether WRITE_PARAMS was acknowledged (None: not sent) and why the values
    are not stored, if they are not. Sent only when the push ``verified`` and no value of the
    file would be lost at a restart (``not_lasting`` of them would)."""
    if verified and not not_lasting:
        ack = link.command(CMD_WRITE_PARAMS)
        if ack is None:
            waited = 3 * link.timeouts.ack
            return False, (
                f"{link.transport.name}: no acknowledgement of WRITE_PARAMS within {waited:.1f} s "
                "(3 tries): the values are set in RAM but may not be stored"
            )
        if not ack:
            return False, (
                f"{link.transport.name}: the board refused WRITE_PARAMS (armed, or its storage "
                "failed): the values are set in RAM only"
            )
        return True, None
    if not_lasting and verified:
        return None, (
            f"not written to flash: {not_lasting} value(s) of the file would not last a "
            "restart (the board computes them at boot)"
        )
    return None, "not written to flash: the push did not verify"


def _send_plan(
    link: BoardLink, steps: list[tuple[str, int | float]], codes: Mapping[str, int]
) -> None:
    """Send planned sets group by group; within a batch group the last value of a name wins."""
    groups: dict[int, dict[str, int | float]] = {}
    for name, value in steps:
        group = push_order(name)[0]
        if group == 0:
            link.set_many([(name, value, codes[name])])  # each selection re-initialises the mixer
            continue
        groups.setdefault(group, {})[name] = value
    for group in sorted(groups):
        items = groups[group]
        if group == 5:
            link.set_sysid(int(items["SYS_ID"]))
            continue
        link.set_many([(n, v, codes[n]) for n, v in items.items()])
