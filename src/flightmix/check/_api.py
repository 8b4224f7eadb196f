"""The preflight check: run every rule on a parameter set or a parameter file.

>>> from flightmix import ParamSet
>>> findings = check_params(ParamSet.from_mapping({"PRIMARY_MIXER": 2, "FAILSAFE_THR": 0.3}))
>>> [(f.rule, f.severity.value) for f in findings]
[('motor-param-unset', 'warning'), ('secondary-invalid', 'info')]
>>> board = {"PRIMARY_MIXER": 2, "USE_MOTOR_PARAM": 0}
>>> [f.rule for f in check_params(ParamSet.from_mapping(board))]
['failsafe-throttle-unset', 'secondary-invalid']
>>> [f.rule for f in check_params({"PRIMARY_MIXER": 2, "FAILSAFE_THR": -1, "USE_MOTOR_PARAM": 0})]
['failsafe-throttle', 'secondary-invalid']
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from flightmix.check import _rules_airframe as rules_airframe
from flightmix.check import _rules_header as rules_header
from flightmix.check import _rules_layout as rules_layout
from flightmix.check import _rules_matrix as rules_matrix
from flightmix.check import _rules_mixer as rules_mixer
from flightmix.check import _rules_motor as rules_motor
from flightmix.check import _rules_motor_airframe as rules_motor_airframe
from flightmix.check._airframes import ExpectedAirframe, expected_airframe
from flightmix.check._context import Context, build_context
from flightmix.check._findings import Finding, Severity, make, sort_findings
from flightmix.check._scan import EntryChecker, ScanResult, scan_file, scan_text
from flightmix.errors import EXIT_FOUND_ERROR, EXIT_OK, ParamError, expect_type
from flightmix.firmware import CUSTOM_MIXER_ID, DEFAULT_BOARD, Board, Mixer
from flightmix.firmware import board as get_board
from flightmix.model import Airframe
from flightmix.params import SCHEMA, ParamSet, ParamValue, coerce_value, output_type_param

RuleFunction = Callable[[Context], Iterable[Finding]]
AirframeLike = str | os.PathLike[str] | Airframe | ExpectedAirframe

#: The rule functions, in the order they run.
RULE_FUNCTIONS: tuple[RuleFunction, ...] = (
    rules_mixer.primary_selection,
    rules_mixer.primary_empty,
    rules_mixer.secondary_selection,
    rules_mixer.esc_calibration,
    rules_mixer.overwritten_values,
    rules_mixer.motor_param_canned,
    rules_mixer.motor_param_unset,
    rules_mixer.motor_param_scale,
    rules_mixer.fixed_wing_flag,
    rules_mixer.rc_throttle_axis,
    rules_header.pwm_rates,
    rules_header.timer_groups,
    rules_header.matrix_columns,
    rules_matrix.not_finite,
    rules_matrix.authority,
    rules_matrix.conditioning,
    rules_matrix.lopsided,
    rules_matrix.yaw_balance,
    rules_matrix.hover_output,
    rules_airframe.airframe_rules,
    rules_airframe.secondary_airframe,
    rules_layout.layout_pattern,
    rules_motor_airframe.motor_params_airframe,
    rules_motor.motor_constants,
    rules_motor.num_motors,
    rules_motor.hover_throttle,
    rules_motor.failsafe,
    rules_motor.failsafe_low,
    rules_motor.idle_throttle,
)


@dataclass(frozen=True)
class CheckReport:
    """The result of checking one parameter file.

    Attributes
    ----------
    source
        The file checked (``None`` for a parameter set).
    board
        The board checked against.
    airframe
        The airframe's name, if one was given.
    findings
        Every finding, errors first.
    """

    source: str | None
    board: Board
    airframe: str | None
    findings: tuple[Finding, ...]

    def count(self, severity: Severity) -> int:
        """How many findings have ``severity``."""
        return sum(f.severity == severity for f in self.findings)

    @property
    def errors(self) -> list[Finding]:
        """The findings of severity error."""
        return [f for f in self.findings if f.severity == Severity.ERROR]

    @property
    def warnings(self) -> list[Finding]:
        """The findings of severity warning."""
        return [f for f in self.findings if f.severity == Severity.WARNING]

    @property
    def ok(self) -> bool:
        """No errors: nothing known stops the board arming or flips the vehicle."""
        return not self.errors

    @property
    def exit_code(self) -> int:
        """0 without errors, 1 with."""
        return EXIT_OK if self.ok else EXIT_FOUND_ERROR

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix check --json``)."""
        return {
            "source": self.source,
            "board": self.board.name,
            "airframe": self.airframe,
            "summary": {s.value: self.count(s) for s in Severity},
            "findings": [f.to_json() for f in self.findings],
        }


def check_params(
    params: ParamSet | Mapping[str, object],
    *,
    board: str | Board = DEFAULT_BOARD,
    airframe: AirframeLike | None = None,
    present: Iterable[str] | None = None,
    mixer: Mixer | None = None,
) -> list[Finding]:
    """Run every rule on a parameter set, as the board would hold it after loading it.

    Parameters
    ----------
    params
        The parameters (absent ones take the firmware default). Names the board does not have,
        type codes other than the board's and values that do not fit are reported and left out,
        as rosflight_io would skip them.
    board
        ``varmint`` (default) or ``pixracer-pro``, or a :class:`~flightmix.firmware.Board`.
    airframe
        A canned layout name, an airframe file, an :class:`~flightmix.model.Airframe`,
        or ``None``: the mixer is then also compared with the airframe.
    present
        Every name the parameter file gives, including entries rosflight_io would skip
        (default: those of ``params``); ``primary-missing`` says when PRIMARY_MIXER is given
        but skipped.
    mixer
        The firmware-equivalent mixer the caller already built from ``params``; used (not
        built again) when the board holds ``params`` as given.

    Returns
    -------
    list of Finding
        Errors first, then warnings, then info.
    """
    expect_type(params, Mapping, "params", "a ParamSet or a mapping of names to values")
    for name in params:
        expect_type(name, str, "params", "parameter names as text")
    board_ = get_board(board)
    expected = None if airframe is None else expected_airframe(airframe)
    pset, findings = _board_view(params)
    given = frozenset(pset) if present is None else frozenset(present)
    # Extreme values (a 3e38 gain) overflow float32 on the way; the rules report them.
    with np.errstate(all="ignore"):
        held = mixer if mixer is not None and mixer.params == pset else None
        ctx = build_context(pset, board_, expected, frozenset(pset), given - frozenset(pset),
                            mixer=held)  # fmt: skip
        for rule in RULE_FUNCTIONS:
            findings.extend(_as_held(f, ctx) for f in rule(ctx))
    return sort_findings(findings)


def _as_held(finding: Finding, ctx: Context) -> Finding:
    """A rule's finding that names a parameter whose entry the board skips (a wrong type, a value
    that does not fit) describes the value the board holds instead, and says so: "FIXED_WING = 0"
    is the firmware default, not the file's skipped 1."""
    held = [n for n in finding.params if n in ctx.skipped]
    if not held:
        return finding
    values = ", ".join(f"{n} = {ctx.params.value(n)}" for n in held)
    entries = ", ".join(held)
    return replace(
        finding,
        message=f"{finding.message} (as the board holds it: the file's {entries} entry is "
        f"skipped, so the board keeps {values})",
        fix=f"correct the file's {entries} entry so that the board loads it"
        + (f"; the value needed: {finding.fix}" if finding.fix else ""),
    )


def check_file(
    path: str | os.PathLike[str],
    *,
    board: str | Board = DEFAULT_BOARD,
    airframe: AirframeLike | None = None,
) -> CheckReport:
    """Check the parameter file at ``path``: :func:`~flightmix.check.scan_file`, then
    :func:`check_params` on what the board would accept.

    Raises
    ------
    CheckInputError
        The file is not a parameter file at all (malformed YAML, not a list), or cannot be read.
    """
    return _report(scan_file(path), board, airframe)


def check_text(
    text: str,
    source: str = "<string>",
    *,
    board: str | Board = DEFAULT_BOARD,
    airframe: AirframeLike | None = None,
) -> CheckReport:
    """:func:`check_file` on the contents of a parameter file."""
    return _report(scan_text(text, source), board, airframe)


def _report(scan: ScanResult, board: str | Board, airframe: AirframeLike | None) -> CheckReport:
    board_ = get_board(board)
    expected = None if airframe is None else expected_airframe(airframe)
    findings = [
        *scan.findings,
        *check_params(scan.params, board=board_, airframe=expected, present=scan.names),
    ]
    return CheckReport(
        scan.params.source,
        board_,
        None if expected is None else expected.name,
        tuple(sort_findings(findings)),
    )


def _board_view(params: ParamSet | Mapping[str, object]) -> tuple[ParamSet, list[Finding]]:
    """The parameters the board would accept, and findings for the others."""
    findings: list[Finding] = []
    data: dict[str, ParamValue]
    codes: dict[str, int]
    lines: dict[str, int]
    source: str | None
    if isinstance(params, ParamSet):
        data = dict(params.data)
        codes = dict(params.type_codes)
        source, lines = params.source, dict(params.lines)
    else:
        data, codes, source, lines = {}, {}, None, {}
        for name, raw in params.items():
            spec = SCHEMA.get(name)
            if spec is None:
                data[name] = 0  # reported below; the value does not matter
                continue
            try:
                data[name] = coerce_value(spec.kind, raw)
            except ParamError as exc:
                findings.append(
                    make("param-bad-value", f"{name}: {exc}", "give a value of its type", [name])
                )
                continue
            codes[name] = spec.type_code
    scanner = EntryChecker(source or "<params>")
    keep: dict[str, ParamValue] = {}
    for name, value in data.items():
        line = lines.get(name)
        spec = SCHEMA.get(name)
        if spec is None:
            scanner.unknown_or_long(name, line)
            continue
        if codes.get(name, spec.type_code) != spec.type_code:
            scanner.type_mismatch(name, codes[name], line)
            continue
        if isinstance(value, float) and not math.isfinite(value):
            scanner.non_finite(name, str(value), line)
            continue
        keep[name] = value
    findings.extend(scanner.findings)
    pset = ParamSet(
        keep,
        {n: SCHEMA[n].type_code for n in keep},
        source,
        {n: ln for n, ln in lines.items() if n in keep},
    )
    if CUSTOM_MIXER_ID in (pset.int_value("PRIMARY_MIXER"), pset.int_value("SECONDARY_MIXER")):
        bad = []
        for i in range(10):
            name = output_type_param(i)
            if name in pset and not 0 <= int(pset[name]) <= 3:
                bad.append(name)
                findings.append(
                    make(
                        "output-type-invalid",
                        f"{name} = {pset[name]} is not an output type (0 AUX, 1 servo, 2 motor, "
                        f"3 GPIO): output {i} is not driven as intended",
                        f"set {name} to 2 for a motor, 1 for a servo, 0 if unused",
                        [name],
                        lines=pset.lines,
                    )
                )
        if bad:
            pset = ParamSet(
                {n: v for n, v in pset.data.items() if n not in bad},
                {n: c for n, c in pset.type_codes.items() if n not in bad},
                pset.source,
                {n: ln for n, ln in pset.lines.items() if n not in bad},
            )
    return pset, findings
