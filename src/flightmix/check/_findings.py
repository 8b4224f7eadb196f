"""Findings of ``flightmix check`` and the catalogue of rules that produce them.

Every finding has a stable rule id (kebab-case, listed in :data:`RULES` with its severity and
what it catches), a severity, a one-line message saying what is wrong and why it matters, a
one-line fix, and the parameters involved (with the line of the first where it is known).

>>> f = make("primary-invalid", "PRIMARY_MIXER = 12 is not a mixer", "set it", ["PRIMARY_MIXER"])
>>> f.severity, f.text()
(<Severity.ERROR: 'error'>, 'PRIMARY_MIXER = 12 is not a mixer; set it')
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any


class Severity(StrEnum):
    """How bad a finding is: ``error`` (do not arm), ``warning`` (likely a mistake), ``info``."""

    ERROR = "error"
    WARNING = "warning"
    INFO = "info"

    @property
    def rank(self) -> int:
        """0 for errors, 1 for warnings, 2 for info (the order findings are listed in)."""
        return ("error", "warning", "info").index(self.value)


E, W, INFO = Severity.ERROR, Severity.WARNING, Severity.INFO


@dataclass(frozen=True)
class Rule:
    """One rule of the catalogue: ``id``, ``severity`` of its findings, the ``group`` it
    belongs to, and ``summary``: what it catches."""

    id: str
    severity: Severity
    group: str
    summary: str


@dataclass(frozen=True)
class Finding:
    """One finding of ``flightmix check``.

    Attributes
    ----------
    rule
        The stable rule id (a key of :data:`RULES`).
    severity
        ``error``: the board cannot arm or the vehicle is likely to crash; ``warning``: a likely
        mistake; ``info``: worth knowing.
    message
        What is wrong and why it matters, one line.
    params
        The parameters involved, most important first (may be empty).
    fix
        How to fix it, one line.
    line
        The line of the parameter file where the first parameter is defined, if known.
    """

    rule: str
    severity: Severity
    message: str
    params: tuple[str, ...] = ()
    fix: str | None = None
    line: int | None = None

    def text(self) -> str:
        """The message and the fix as one line."""
        return self.message if not self.fix else f"{self.message}; {self.fix}"

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form: ``rule, severity, message, fix, params, line``."""
        return {
            "rule": self.rule,
            "severity": self.severity.value,
            "message": self.message,
            "fix": self.fix,
            "params": list(self.params),
            "line": self.line,
        }


def make(
    rule: str,
    message: str,
    fix: str | None,
    params: Iterable[str] = (),
    *,
    lines: Mapping[str, int] | None = None,
    line: int | None = None,
) -> Finding:
    """A finding of ``rule`` (severity from the catalogue); ``line`` defaults to the line of the
    first of ``params`` found in ``lines``."""
    spec = RULES[rule]
    names = tuple(dict.fromkeys(params))
    if line is None and lines:
        line = next((lines[p] for p in names if p in lines), None)
    return Finding(rule, spec.severity, message, names, fix, line)


def compact_numbers(numbers: Iterable[int]) -> str:
    """``0-3, 5`` for 0, 1, 2, 3, 5: runs of three or more as ranges.

    >>> compact_numbers([0, 1, 2, 3, 5, 7, 8])
    '0-3, 5, 7, 8'
    """
    nums = sorted(set(numbers))
    parts: list[str] = []
    i = 0
    while i < len(nums):
        j = i
        while j + 1 < len(nums) and nums[j + 1] == nums[j] + 1:
            j += 1
        if j - i >= 2:
            parts.append(f"{nums[i]}-{nums[j]}")
        else:
            parts.extend(str(n) for n in nums[i : j + 1])
        i = j + 1
    return ", ".join(parts)


def compact_names(names: Iterable[str]) -> str:
    """Parameter names with runs of indices folded: ``PRI_MIXER_PWM_0..3, MOTOR_KV``.

    >>> compact_names(["PRI_MIXER_PWM_0", "PRI_MIXER_PWM_1", "PRI_MIXER_PWM_2", "MOTOR_KV"])
    'PRI_MIXER_PWM_0..2, MOTOR_KV'
    """
    groups: dict[str, list[int]] = {}
    order: list[str] = []
    for name in names:
        head, _, tail = name.rpartition("_")
        key = head + "_" if head and tail.isdigit() else name
        if key not in groups:
            groups[key] = []
            order.append(key)
        if key != name:
            groups[key].append(int(tail))
    out = []
    for key in order:
        idx = groups[key]
        if not idx:
            out.append(key)
        elif len(idx) >= 3 and sorted(idx) == list(range(min(idx), max(idx) + 1)):
            out.append(f"{key}{min(idx)}..{max(idx)}")
        else:
            out.extend(f"{key}{i}" for i in idx)
    return ", ".join(out)


def sort_findings(findings: Iterable[Finding]) -> list[Finding]:
    """Errors first, then warnings, then info; within a severity in catalogue order, then by
    line (findings without a line last), stable otherwise."""
    order = {rule: i for i, rule in enumerate(RULES)}
    return sorted(
        findings,
        key=lambda f: (f.severity.rank, order.get(f.rule, len(order)), f.line or 10**9),
    )


def _rules(*rules: Rule) -> dict[str, Rule]:
    return {r.id: r for r in rules}


#: Every rule of ``flightmix check``, by id, in the order findings are reported.
RULES: Mapping[str, Rule] = _rules(
    # -- the parameter file, as rosflight_io loads it -------------------------------------------
    Rule(
        "param-unknown",
        E,
        "file",
        "a name the board does not have (a typo): rosflight_io skips it; names the closest "
        "board parameters",
    ),
    Rule(
        "param-legacy-name",
        E,
        "file",
        "a pre-2.0 name (MIXER, MOTOR_MIN_PWM, ...): rosflight_io skips it; names its 2.0 "
        "replacement",
    ),
    Rule(
        "param-name-too-long",
        E,
        "file",
        "a name longer than 16 characters: the board cannot hold it",
    ),
    Rule(
        "param-type-mismatch",
        E,
        "file",
        "a type code other than the board's (6 INT32, 9 REAL32): rosflight_io skips the entry",
    ),
    Rule(
        "param-bad-value",
        E,
        "file",
        "a value that does not fit its type (4.2 for an integer, text, out of range)",
    ),
    Rule(
        "param-bad-entry",
        E,
        "file",
        "an entry that is not a {name, type, value} mapping",
    ),
    Rule(
        "param-duplicate",
        W,
        "file",
        "a name given twice: the last entry wins, silently",
    ),
    Rule(
        "matrix-not-finite",
        E,
        "file",
        "a NaN or infinite mixer matrix entry: every output it feeds is NaN",
    ),
    # -- mixer selection ---------------------------------------------------------------------------
    Rule(
        "primary-missing",
        E,
        "mixer",
        "no PRIMARY_MIXER in the file: a board at defaults has 255 and cannot arm",
    ),
    Rule(
        "primary-invalid",
        E,
        "mixer",
        "PRIMARY_MIXER is not 0..11: mixing is disabled and the board cannot arm",
    ),
    Rule(
        "primary-empty",
        E,
        "mixer",
        "a custom primary that drives nothing: no motor or servo output on the board, or an "
        "all-zero matrix",
    ),
    Rule(
        "secondary-invalid",
        INFO,
        "mixer",
        "SECONDARY_MIXER is not 0..11: the secondary is a copy of the primary",
    ),
    Rule(
        "secondary-vtail-inverted",
        W,
        "mixer",
        "canned secondary 10: the firmware pseudo-inverts it and the V-tail gains double",
    ),
    Rule(
        "secondary-fixedwing-inverted",
        INFO,
        "mixer",
        "canned secondary 9: the firmware pseudo-inverts it (same gains as the primary)",
    ),
    Rule(
        "esc-calibration-primary",
        W,
        "mixer",
        "ESC calibration as primary: not a flight mixer, and RC throttle only gives 0 or idle",
    ),
    Rule(
        "mixer-values-overwritten",
        W,
        "mixer",
        "a canned mixer selected while the file holds other PRI_/SEC_MIXER values: the "
        "firmware overwrites them",
    ),
    Rule(
        "output-type-invalid",
        E,
        "mixer",
        "PRI_MIXER_OUT_i not 0..3 (0 AUX, 1 servo, 2 motor, 3 GPIO)",
    ),
    Rule(
        "motor-param-canned",
        E,
        "mixer",
        "USE_MOTOR_PARAM = 1 with a canned primary: motor constants never loaded, outputs "
        "scaled wrongly",
    ),
    Rule(
        "motor-param-scale",
        E,
        "mixer",
        "custom entries the size of throttle fractions with USE_MOTOR_PARAM = 1, or of "
        "Omega^2 gains with 0 (every motor saturates)",
    ),
    Rule(
        "motor-param-mixed",
        W,
        "mixer",
        "canned primary with a custom secondary designed with motor parameters (the user "
        "guide's warning)",
    ),
    Rule(
        "fixed-wing-flag",
        E,
        "mixer",
        "FIXED_WING disagrees with the mixer (yaw cut, saturation and reversals on the wrong path)",
    ),
    Rule(
        "rc-throttle-axis",
        E,
        "mixer",
        "RC throttle (u[RC_F_AXIS]) drives no motor up: e.g. RC_F_AXIS other than 0 with a "
        "fixed-wing mixer",
    ),
    # -- header and board --------------------------------------------------------------------------
    Rule(
        "pwm-rate-zero",
        E,
        "header",
        "a motor or servo output (or the output setting its timer group's rate) at 0 Hz: the "
        "driver divides by zero",
    ),
    Rule(
        "pwm-rate-zero-aux",
        W,
        "header",
        "an AUX or GPIO output at 0 Hz: the driver divides by zero if it is set up or driven "
        "by an aux command",
    ),
    Rule(
        "pwm-rate-invalid",
        E,
        "header",
        "a rate that is neither standard PWM (0..490 Hz) nor DShot (150000..1200000 Hz)",
    ),
    Rule(
        "pwm-group-conflict",
        W,
        "header",
        "outputs of one timer group at different rates, harmlessly: names the group and the rate "
        "that wins",
    ),
    Rule(
        "pwm-group-harmful",
        E,
        "header",
        "a timer group's winning rate changes what an actuator gets: a multirotor motor down to "
        "50 Hz or less, a servo above 330 Hz or on DShot, a motor on DShot instead of PWM or "
        "the other way",
    ),
    Rule(
        "motor-rate-low",
        W,
        "header",
        "multirotor motors set to 50 Hz or less: slow attitude response",
    ),
    Rule(
        "servo-rate-high",
        E,
        "header",
        "servos above 330 Hz (490 Hz, DShot): servos overheat or jitter",
    ),
    Rule(
        "matrix-aux-column",
        W,
        "header",
        "matrix entries in columns of AUX or GPIO outputs: the mixer ignores them",
    ),
    Rule(
        "output-not-on-board",
        E,
        "header",
        "motors, servos or matrix entries on outputs the board does not have",
    ),
    Rule(
        "matrix-passthrough-motor",
        W,
        "header",
        "non-zero rows 6..9 feeding motors: offboard pass-through commands move the motors",
    ),
    # -- matrix health -----------------------------------------------------------------------------
    Rule(
        "axis-no-authority",
        E,
        "matrix",
        "an axis the vehicle needs (throttle, roll, pitch, yaw) drives no output",
    ),
    Rule(
        "motor-no-effect",
        E,
        "matrix",
        "a motor output that no wrench input drives",
    ),
    Rule(
        "motor-duplicate",
        E,
        "matrix",
        "two motor columns identical: the mixer cannot tell those motors apart",
    ),
    Rule(
        "matrix-rank",
        E,
        "matrix",
        "axes that drive the outputs in dependent patterns (rank-deficient matrix)",
    ),
    Rule(
        "matrix-condition",
        W,
        "matrix",
        "axes that are nearly dependent (condition number above 10, rows normalised)",
    ),
    Rule(
        "authority-lopsided",
        W,
        "matrix",
        "roll, pitch or yaw gains stronger one way than the other (or changing total thrust)",
    ),
    Rule(
        "yaw-not-cancelled",
        W,
        "matrix",
        "at hover the clockwise and counter-clockwise rotors do not cancel: the vehicle yaws",
    ),
    Rule(
        "hover-output-above-2",
        W,
        "matrix",
        "the firmware's 'Output from mixer is X! Check mixer' (output above 2) reached at hover",
    ),
    # -- without an airframe: the canned layouts' pattern -----------------------------------------
    Rule(
        "layout-pattern",
        W,
        "airframe",
        "without --airframe, a custom multirotor mixer that matches a canned layout except for "
        "one swapped pair of motor columns or one flipped spin, or whose columns imply a rotor "
        "spinning like its neighbours (or its coaxial partner)",
    ),
    Rule(
        "layout-unchecked",
        INFO,
        "airframe",
        "without --airframe, a custom multirotor mixer whose wiring only an airframe can check",
    ),
    # -- against an airframe -----------------------------------------------------------------------
    Rule(
        "airframe-output",
        E,
        "airframe",
        "a rotor or surface on an output the mixer does not drive as such, or a mixer motor "
        "with no rotor",
    ),
    Rule(
        "airframe-swapped",
        E,
        "airframe",
        "motors swapped between outputs (or an output mixed as another motor)",
    ),
    Rule(
        "airframe-spin-reversed",
        E,
        "airframe",
        "a rotor spinning the other way than the mixer expects",
    ),
    Rule(
        "airframe-roll-sign",
        E,
        "airframe",
        "a roll gain with the wrong sign (one motor or the whole vehicle)",
    ),
    Rule(
        "airframe-pitch-sign",
        E,
        "airframe",
        "a pitch gain with the wrong sign (one motor or the whole vehicle)",
    ),
    Rule(
        "airframe-mismatch",
        E,
        "airframe",
        "an output whose gains have other signs than the airframe needs",
    ),
    Rule(
        "airframe-gain",
        W,
        "airframe",
        "an output whose gains have the airframe's signs but not its proportions",
    ),
    Rule(
        "secondary-airframe",
        E,
        "airframe",
        "a secondary mixer (it mixes offboard commands on the rows RC override does not take) "
        "that does not match the airframe: outputs swapped, a spin, roll or pitch reversed, a "
        "motor on the wrong output",
    ),
    Rule(
        "secondary-airframe-gain",
        W,
        "airframe",
        "a secondary mixer output with the airframe's signs but not its proportions",
    ),
    Rule(
        "motor-params-airframe",
        W,
        "airframe",
        "with USE_MOTOR_PARAM = 1, board motor or propeller parameters differ from the "
        "airframe's, or a rotor has its own motor or propeller (the firmware's model is shared)",
    ),
    # -- motors, hover and arming ------------------------------------------------------------------
    Rule(
        "motor-kv-units",
        E,
        "motor",
        "MOTOR_KV that looks like rpm/V (the firmware wants V s/rad)",
    ),
    Rule(
        "prop-diameter-units",
        E,
        "motor",
        "PROP_DIAMETER that looks like inches (the firmware wants metres)",
    ),
    Rule(
        "motor-resistance",
        E,
        "motor",
        "MOTOR_RESISTANCE zero or negative",
    ),
    Rule(
        "motor-constants",
        E,
        "motor",
        "other motor-model parameters that are not physical (MOTOR_KV below 1e-7, PROP_CT, "
        "PROP_CQ, NO_LOAD_CURRENT, BATT_VOLT_MAX)",
    ),
    Rule(
        "num-motors",
        W,
        "motor",
        "NUM_MOTORS differs from the mixer's motors: the maximum thrust (newtons per "
        "throttle) is wrong",
    ),
    Rule(
        "hover-impossible",
        E,
        "motor",
        "the motors cannot lift the airframe's mass at full battery",
    ),
    Rule(
        "hover-throttle-high",
        W,
        "motor",
        "hover throttle above 0.8 at full battery: no margin to manoeuvre",
    ),
    Rule(
        "failsafe-throttle",
        E,
        "motor",
        "FAILSAFE_THR set outside 0..1 (e.g. -1) on a multirotor: the board cannot arm",
    ),
    Rule(
        "failsafe-throttle-low",
        W,
        "motor",
        "FAILSAFE_THR far below the airframe's hover throttle (the failsafe command under half "
        "the hover command): on RC loss the vehicle falls instead of sinking",
    ),
    Rule(
        "motor-param-unset",
        W,
        "mixer",
        "no USE_MOTOR_PARAM in the file: loading keeps the board's own value, which may be in "
        "the other units than the mixer's",
    ),
    Rule(
        "failsafe-throttle-unset",
        W,
        "motor",
        "no FAILSAFE_THR in the file on a multirotor: loading keeps the board's own value, which "
        "must be in 0..1 to arm (the firmware default -1 is not)",
    ),
    Rule(
        "idle-above-hover",
        E,
        "motor",
        "MOTOR_IDLE_THR at or above the hover throttle: lifts off when armed, yaw cut at hover",
    ),
)
