"""The corpus: each faulty file is a good file with one mistake injected, and produces its rule;
the good files produce no error and no warning."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from check_helpers import (
    AIRFRAMES,
    GOOD,
    Entries,
    Mutation,
    scale_entry,
    scale_row,
    sets,
)

from flightmix.check import RULES, Severity, check_file
from flightmix.firmware._boards import BOARDS

QUAD_AIRFRAME = str(AIRFRAMES / "quad_x.yaml")


@dataclass(frozen=True)
class Case:
    """One injected mistake: the good file it starts from, the edit, the rule it must give."""

    id: str
    base: str
    mutate: Mutation
    rule: str
    airframe: str | None = None
    board: str = "varmint"
    #: Text the finding's message or fix must contain.
    says: str = ""


def _add(line: str) -> Mutation:
    return lambda e: e.append(line)


def _rename(old: str, new: str) -> Mutation:
    return lambda e: e.rename(old, new)


def _remove(name: str) -> Mutation:
    return lambda e: e.remove(name)


def _retype(name: str, code: int) -> Mutation:
    return lambda e: e.set(name, e.items[name][1], code)


def _secondary_copy(row: int, col: int, factor: float) -> Mutation:
    """A custom secondary copied from the primary, one entry scaled by ``factor``."""

    def apply(e: Entries) -> None:
        e.set("SECONDARY_MIXER", 11)
        for a in range(10):
            for c in range(10):
                e.set_m(a, c, e.m(a, c), "SEC")
        e.set_m(row, col, e.m(row, col) * factor, "SEC")

    return apply


def _swap_columns(b: int, c: int) -> Mutation:
    def apply(e: Entries) -> None:
        for a in range(10):
            x, y = e.m(a, b), e.m(a, c)
            e.set_m(a, b, y)
            e.set_m(a, c, x)

    return apply


def _zero_column(b: int) -> Mutation:
    def apply(e: Entries) -> None:
        for a in range(6):
            e.set_m(a, b, 0.0)

    return apply


def _copy_column(src: int, dst: int) -> Mutation:
    def apply(e: Entries) -> None:
        for a in range(10):
            e.set_m(a, dst, e.m(a, src))

    return apply


def _row_from(dst: int, src: int, keep: float = 0.0) -> Mutation:
    def apply(e: Entries) -> None:
        for b in range(4):
            e.set_m(dst, b, e.m(src, b) + keep * e.m(dst, b))

    return apply


def _move_motor(src: int, dst: int) -> Mutation:
    """Wire the mixer's motor of output ``src`` to output ``dst`` (the airframe keeps ``src``)."""

    def apply(e: Entries) -> None:
        for a in range(10):
            e.set_m(a, dst, e.m(a, src))
            e.set_m(a, src, 0.0)
        e.set(f"PRI_MIXER_OUT_{src}", 0)
        e.set(f"PRI_MIXER_OUT_{dst}", 2)
        for i in range(4, 8):
            e.set(f"PRI_MIXER_PWM_{i}", 490)

    return apply


def _canned_primary_physical_secondary(e: Entries) -> None:
    for a in range(10):
        for b in range(10):
            e.set_m(a, b, e.m(a, b), "SEC")
    e.set("PRIMARY_MIXER", 2)
    e.set("SECONDARY_MIXER", 11)
    e.set("USE_MOTOR_PARAM", 0)


def _fresh_custom(e: Entries) -> None:
    """PRIMARY_MIXER = 11 with the values a fresh custom mixer has: every header value 0."""
    e.set("PRIMARY_MIXER", 11)
    for i in range(10):
        e.set(f"PRI_MIXER_OUT_{i}", 0)
        e.set(f"PRI_MIXER_PWM_{i}", 0)


def _zero_matrix(e: Entries) -> None:
    for a in range(10):
        for b in range(10):
            e.set_m(a, b, 0.0)


def _servo_on_4_setter_zero(e: Entries) -> None:
    e.set("PRI_MIXER_OUT_4", 1)
    e.set("PRI_MIXER_PWM_7", 0)


CASES: tuple[Case, ...] = (
    # -- the file, as rosflight_io loads it ----------------------------------------------------
    Case("typo", "quad_x", _rename("FAILSAFE_THR", "FAILSAFE_THRR"), "param-unknown",
         says="did you mean FAILSAFE_THR"),
    Case("legacy-mixer", "quad_x", _add("- {name: MIXER, type: 6, value: 2}"),
         "param-legacy-name", says="PRIMARY_MIXER"),
    Case("legacy-min-pwm", "quad_x", _add("- {name: MOTOR_MIN_PWM, type: 6, value: 1000}"),
         "param-legacy-name"),
    Case("name-too-long", "quad_x", _add("- {name: MOTOR_RESISTANCE_OHM, type: 9, value: 0.1}"),
         "param-name-too-long"),
    Case("type-code", "quad_x", _retype("PRIMARY_MIXER", 9), "param-type-mismatch",
         says="stores it as 6"),
    Case("int-not-whole", "quad_normalised", sets(PRI_MIXER_OUT_0=2.5), "param-bad-value"),
    Case("entry-missing-type", "quad_x", _add("- {name: RC_F_AXIS, value: 2}"), "param-bad-entry"),
    Case("duplicate", "quad_x", _add("- {name: PRIMARY_MIXER, type: 6, value: 11}"),
         "param-duplicate", says="wins"),
    Case("nan-gain", "quad_normalised", sets(PRI_MIXER_3_0=".nan"), "matrix-not-finite"),
    # -- mixer selection -------------------------------------------------------------------------
    Case("no-primary", "quad_x", _remove("PRIMARY_MIXER"), "primary-missing"),
    Case("primary-12", "quad_x", sets(PRIMARY_MIXER=12), "primary-invalid"),
    Case("fresh-custom", "quad_x", _fresh_custom, "primary-empty"),
    Case("zero-matrix", "quad_normalised", _zero_matrix, "primary-empty"),
    Case("secondary-vtail", "vtail", sets(SECONDARY_MIXER=10), "secondary-vtail-inverted",
         says="double"),
    Case("secondary-fixedwing", "fixedwing", sets(SECONDARY_MIXER=9),
         "secondary-fixedwing-inverted"),
    Case("esc-calibration", "quad_x", sets(PRIMARY_MIXER=0), "esc-calibration-primary"),
    Case("custom-values-canned", "quad_x", sets(PRI_MIXER_3_0=0.5), "mixer-values-overwritten",
         says="PRIMARY_MIXER = 11"),
    Case("output-type-7", "quad_normalised", sets(PRI_MIXER_OUT_2=7), "output-type-invalid"),
    Case("canned-motor-param", "quad_x", sets(USE_MOTOR_PARAM=1), "motor-param-canned"),
    Case("omega2-without-motor-param", "quad_physical", sets(USE_MOTOR_PARAM=0),
         "motor-param-scale", says="saturates"),
    Case("throttle-with-motor-param", "quad_normalised", sets(USE_MOTOR_PARAM=1),
         "motor-param-scale", says="throttle fractions"),
    Case("canned-primary-physical-secondary", "quad_physical", _canned_primary_physical_secondary,
         "motor-param-mixed"),
    Case("fixed-wing-flag-quad", "quad_x", sets(FIXED_WING=1), "fixed-wing-flag"),
    Case("fixed-wing-flag-vtail", "vtail", sets(FIXED_WING=0), "fixed-wing-flag"),
    Case("rc-axis-vtail", "vtail", sets(RC_F_AXIS=2), "rc-throttle-axis", says="RC_F_AXIS = 0"),
    Case("rc-axis-quad", "quad_x", sets(RC_F_AXIS=0), "rc-throttle-axis", says="RC_F_AXIS = 2"),
    Case("fz-sign", "quad_normalised", scale_row(2, -1.0), "rc-throttle-axis"),
    # -- header ----------------------------------------------------------------------------------
    Case("pwm-zero-motor", "quad_normalised", sets(PRI_MIXER_PWM_1=0), "pwm-rate-zero"),
    Case("pwm-zero-group-setter", "quad_normalised", _servo_on_4_setter_zero, "pwm-rate-zero",
         says="output 7"),
    Case("pwm-zero-aux", "quad_normalised", sets(PRI_MIXER_PWM_5=0), "pwm-rate-zero-aux"),
    Case("pwm-1000", "quad_normalised", sets(PRI_MIXER_PWM_0=1000), "pwm-rate-invalid"),
    Case("group-conflict", "quad_normalised", sets(PRI_MIXER_PWM_0=400), "pwm-group-conflict",
         says="runs at 490 Hz"),
    Case("group-slows-motors", "quad_normalised", sets(PRI_MIXER_PWM_3=50), "pwm-group-harmful",
         says="motor outputs 0-2 ask for 490 Hz but run at 50 Hz"),
    Case("group-dshot-motors", "quad_normalised", sets(PRI_MIXER_PWM_3=600000),
         "pwm-group-harmful", says="get DShot (600000 Hz)"),
    Case("group-fast-servos", "fixedwing_custom", sets(PRI_MIXER_PWM_3=490), "pwm-group-harmful",
         says="servo outputs 0-2 ask for 50 Hz but run at 490 Hz"),
    Case("group-conflict-varmint", "quad_normalised",
         sets(PRI_MIXER_PWM_4=490, PRI_MIXER_PWM_5=490), "pwm-group-conflict",
         says="timer group outputs 4-7"),
    Case("motors-50", "quad_normalised",
         sets(PRI_MIXER_PWM_0=50, PRI_MIXER_PWM_1=50, PRI_MIXER_PWM_2=50, PRI_MIXER_PWM_3=50),
         "motor-rate-low"),
    Case("servos-490", "fixedwing_custom",
         sets(PRI_MIXER_PWM_0=490, PRI_MIXER_PWM_1=490, PRI_MIXER_PWM_2=490, PRI_MIXER_PWM_3=490),
         "servo-rate-high"),
    Case("aux-column", "quad_normalised", sets(PRI_MIXER_3_5=0.2), "matrix-aux-column"),
    Case("off-board", "quad_normalised", sets(PRI_MIXER_2_9=-1.0), "output-not-on-board",
         board="pixracer-pro"),
    Case("passthrough", "quad_normalised", sets(PRI_MIXER_6_0=0.5), "matrix-passthrough-motor"),
    # -- matrix health ---------------------------------------------------------------------------
    Case("no-pitch", "quad_normalised", scale_row(4, 0.0), "axis-no-authority"),
    Case("dead-motor", "quad_normalised", _zero_column(3), "motor-no-effect"),
    Case("copied-column", "quad_normalised", _copy_column(0, 2), "motor-duplicate"),
    Case("dependent-rows", "quad_normalised", _row_from(4, 3), "matrix-rank"),
    Case("ill-conditioned", "quad_normalised", _row_from(4, 3, keep=0.05), "matrix-condition"),
    Case("lopsided-roll", "quad_normalised", scale_entry(3, 0, 2.0), "authority-lopsided"),
    Case("three-ccw", "quad_normalised", scale_entry(5, 1, -1.0), "yaw-not-cancelled"),
    Case("fz-times-5", "quad_normalised", scale_row(2, 5.0), "hover-output-above-2"),
    # -- without an airframe: the canned layouts' pattern (issue 13, item 3) ---------------------
    Case("swapped-no-airframe", "quad_normalised", _swap_columns(0, 1), "layout-pattern",
         says="outputs 0 and 1"),
    Case("spin-no-airframe", "quad_normalised", scale_entry(5, 2, -1.0), "layout-pattern",
         says="output 2"),
    Case("custom-no-airframe", "quad_normalised", lambda e: None, "layout-unchecked",
         says="--airframe"),
    # -- against the airframe --------------------------------------------------------------------
    Case("swapped", "quad_normalised", _swap_columns(0, 1), "airframe-swapped",
         airframe=QUAD_AIRFRAME, says="outputs 0 and 1"),
    Case("swapped-canned-name", "quad_normalised", _swap_columns(1, 3), "airframe-swapped",
         airframe="quad_x", says="outputs 1 and 3"),
    Case("spin-reversed", "quad_normalised", scale_entry(5, 0, -1.0), "airframe-spin-reversed",
         airframe=QUAD_AIRFRAME, says="output 0"),
    Case("roll-sign", "quad_normalised", scale_entry(3, 2, -1.0), "airframe-roll-sign",
         airframe=QUAD_AIRFRAME, says="PRI_MIXER_3_2 = 0.3536"),
    Case("pitch-reversed", "quad_normalised", scale_row(4, -1.0), "airframe-pitch-sign",
         airframe=QUAD_AIRFRAME, says="every output"),
    Case("wrong-output", "quad_normalised", _move_motor(3, 4), "airframe-output",
         airframe=QUAD_AIRFRAME, says="output 3"),
    Case("wrong-layout", "quad_x", sets(), "airframe-mismatch", airframe="quad_plus"),
    Case("aileron-reversed", "fixedwing_custom", sets(REV_AILERON=1), "airframe-roll-sign",
         airframe=str(AIRFRAMES / "fixedwing_aetr.yaml"), says="set REV_AILERON = 0"),
    Case("gain-off", "quad_normalised", scale_entry(3, 0, 1.6), "airframe-gain",
         airframe=QUAD_AIRFRAME),
    Case("kv-off-airframe", "quad_physical", scale_entry(0, 0, 1.0), "motor-params-airframe",
         airframe=QUAD_AIRFRAME),
    # -- motors, hover, arming -------------------------------------------------------------------
    Case("kv-rpm", "quad_physical", sets(MOTOR_KV=920), "motor-kv-units", says="0.01038"),
    Case("diameter-inches", "quad_physical", sets(PROP_DIAMETER=10), "prop-diameter-units",
         says="0.254"),
    Case("zero-resistance", "quad_physical", sets(MOTOR_RESISTANCE=0), "motor-resistance"),
    Case("zero-ct", "quad_physical", sets(PROP_CT=0), "motor-constants"),
    Case("num-motors", "quad_physical", sets(NUM_MOTORS=6), "num-motors"),
    Case("battery-5v", "quad_physical", sets(BATT_VOLT_MAX=5), "hover-impossible",
         airframe=QUAD_AIRFRAME),
    Case("battery-7v", "quad_physical", sets(BATT_VOLT_MAX=7), "hover-throttle-high",
         airframe=QUAD_AIRFRAME),
    Case("failsafe-default", "quad_x", sets(FAILSAFE_THR=-1), "failsafe-throttle"),
    Case("failsafe-far-below-hover", "quad_physical", sets(FAILSAFE_THR=0.05),
         "failsafe-throttle-low", airframe=QUAD_AIRFRAME, says="far below the hover throttle"),
    Case("secondary-other-layout", "quad_normalised", sets(SECONDARY_MIXER=1),
         "secondary-airframe", airframe=QUAD_AIRFRAME, says="SECONDARY_MIXER = 1 (quad_plus)"),
    Case("secondary-roll-sign", "quad_normalised", _secondary_copy(3, 2, -1.0),
         "secondary-airframe", airframe=QUAD_AIRFRAME, says="SEC_MIXER_3_2"),
    Case("secondary-gain", "quad_normalised", _secondary_copy(3, 2, 2.0),
         "secondary-airframe-gain", airframe=QUAD_AIRFRAME, says="SEC_MIXER_3_2"),
    Case("secondary-not-a-mixer", "quad_x", sets(SECONDARY_MIXER=200), "secondary-invalid"),
    Case("motor-param-not-in-file", "quad_x", _remove("USE_MOTOR_PARAM"), "motor-param-unset"),
    Case("failsafe-not-in-file", "quad_x", _remove("FAILSAFE_THR"), "failsafe-throttle-unset",
         says="keeps the board's own value"),
    Case("idle-0.6", "quad_x", sets(MOTOR_IDLE_THR=0.6), "idle-above-hover"),
    Case("idle-above-real-hover", "quad_normalised", sets(MOTOR_IDLE_THR=0.4), "idle-above-hover",
         airframe=QUAD_AIRFRAME),
)  # fmt: skip


def _kv_off(e: Entries) -> None:
    e.set("MOTOR_KV", repr(e.get("MOTOR_KV") * 1.05))


CASES = tuple(
    Case(c.id, c.base, _kv_off, c.rule, c.airframe, c.board, c.says)
    if c.id == "kv-off-airframe"
    else c
    for c in CASES
)


def _faulty(case: Case, tmp_path: Path) -> Path:
    entries = Entries.read(GOOD[case.base][0])
    case.mutate(entries)
    return entries.write(tmp_path / f"{case.id}.yaml")


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_injected_mistake_produces_its_rule(case: Case, tmp_path: Path) -> None:
    path = _faulty(case, tmp_path)
    report = check_file(path, board=case.board, airframe=case.airframe)
    hits = [f for f in report.findings if f.rule == case.rule]
    assert hits, f"{case.rule} not found in {[f.rule for f in report.findings]}"
    rule = RULES[case.rule]
    for f in hits:
        assert f.severity == rule.severity
        assert f.message and f.fix, f
        assert "\n" not in f.text()
    if case.says:
        assert any(case.says in f.text() for f in hits), [f.text() for f in hits]
    assert report.exit_code == (1 if report.errors else 0)
    if rule.severity == Severity.ERROR:
        assert report.exit_code == 1


@pytest.mark.parametrize("board", list(BOARDS))
@pytest.mark.parametrize("with_airframe", [False, True], ids=["alone", "airframe"])
@pytest.mark.parametrize("name", list(GOOD))
def test_good_files_have_no_error_and_no_warning(
    name: str, with_airframe: bool, board: str
) -> None:
    path, airframe = GOOD[name]
    report = check_file(path, board=board, airframe=airframe if with_airframe else None)
    bad = [f"{f.rule}: {f.text()}" for f in report.findings if f.severity != Severity.INFO]
    assert not bad, bad
    assert report.exit_code == 0
    assert {f.rule for f in report.findings} <= {"secondary-invalid", "layout-unchecked"}


def test_the_corpus_covers_every_rule() -> None:
    covered = {c.rule for c in CASES}
    assert covered == set(RULES)


def test_the_good_files_are_loadable_by_the_strict_loader() -> None:
    from flightmix.params import load_params

    for path, _ in GOOD.values():
        assert len(load_params(path)) > 0


def test_timer_groups_are_the_boards(tmp_path: Path) -> None:
    """Outputs 4, 5 at 490 Hz and 6, 7 at 50 Hz: one group on the Varmint, two on the Pixracer."""
    entries = Entries.read(GOOD["quad_normalised"][0])
    sets(PRI_MIXER_PWM_4=490, PRI_MIXER_PWM_5=490)(entries)
    path = entries.write(tmp_path / "split.yaml")
    varmint = check_file(path, board="varmint")
    pixracer = check_file(path, board="pixracer-pro")
    assert [f.rule for f in varmint.findings if f.rule == "pwm-group-conflict"] == [
        "pwm-group-conflict"
    ]
    assert "output 7 is written last" in varmint.findings[0].message
    assert not [f for f in pixracer.findings if f.rule == "pwm-group-conflict"]
