"""What "flew" means: the criteria a simulated flight is judged by (pure functions on arrays).

A flight gets one :data:`VERDICTS` value, from the criteria below, each measured on the trace
and reported as a :class:`Criterion` (the measured value, its limit, its unit, passed or not):

``crashed``
    The physics stopped the flight: a ground impact above 2 m/s, a tilt past 90 degrees
    (unless the scenario allows it), leaving the 1 km box, or a state that is no longer finite.
``did-not-take-off``
    The board refused to arm, the rotors cannot lift the weight, or a scenario that asks for an
    altitude never got :data:`TAKE_OFF_M` up.
``lost-control``
    Any other criterion failed: a body rate, tilt or attitude error held too long, an altitude
    not reached or not held, a step not followed.
``not-applicable``
    Nothing was flown that could be judged (a scenario that never arms and starts on the
    ground).
``flew``
    Every judged criterion passed.

The criteria (all limits are module constants, stated in ``docs/scenarios.md``):

- Every flight that is armed or starts in the air: the largest body rate held for
  :data:`HELD_S` (norm of p, q, r) at most :data:`MAX_HELD_RATE_RAD_S`; unless the scenario
  allows any attitude (``allow_tilt``), the largest tilt held for :data:`HELD_S` at most
  :data:`MAX_HELD_TILT_DEG`.
- While airborne with roll and pitch set-points (offboard angle mode): the largest roll or pitch
  error held for :data:`ERROR_HELD_S` at most :data:`MAX_HELD_ATTITUDE_ERROR_DEG`; the largest
  tilt at most :data:`TILT_MARGIN_DEG` above the largest commanded angle. With a yaw-rate
  set-point: the largest yaw-rate error held for :data:`ERROR_HELD_S` at most
  :data:`MAX_HELD_YAW_RATE_ERROR_RAD_S`.
- Each altitude target (the scenario's altitude hold): reached within :data:`ALTITUDE_BAND_M`
  within :data:`REACH_S` of the target being set (or of arming), then held within
  :data:`ALTITUDE_BAND_M` from :data:`SETTLE_S` after that until the target changes or the
  flight ends; the highest point at
  least :data:`TAKE_OFF_M`, else ``did-not-take-off``.
- Each ``step`` marker: :data:`STEP_REACH_FRACTION` of the step reached within
  :data:`STEP_REACH_S` (the wrong sign never reaches it), overshoot at most
  :data:`MAX_OVERSHOOT`, and, when the set-point is held :data:`MIN_HELD_FOR_FINAL_S` or more,
  the mean of the last :data:`FINAL_WINDOW_S` before it changes again within
  :data:`FINAL_TOLERANCE` of the step from the target. A criterion the flight was too short to
  reach (an altitude or a step level not reached before the end) is reported, not judged.
- Each pass-through (offboard mode 0) command that moves Qx, Qy or Qz away from zero (the
  fixed-wing steps): the roll, pitch or yaw rate's mean change over :data:`ANSWER_WINDOW_S`
  after it, in the command's direction, at least :data:`MIN_ANSWER_RAD_S` (a reversed
  aileron, elevator or rudder answers the wrong way; a runaway fails the held-rate limit).
- Horizontal drift from the start at the end, when every angle set-point is level: at most
  :data:`MAX_DRIFT_M`, judged in still air only (reported, not judged, under wind: the firmware
  has no position loop).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.sim._attitude import tilt_rad
from flightmix.sim._scenario import Event, Scenario

VERDICTS: tuple[str, ...] = (
    "flew",
    "did-not-take-off",
    "lost-control",
    "crashed",
    "not-applicable",
)

#: A rate or tilt must be held this long (s) to count as lost control.
HELD_S = 0.5
#: An attitude or yaw-rate error must be held this long (s).
ERROR_HELD_S = 1.0
MAX_HELD_RATE_RAD_S = 10.0
MAX_HELD_TILT_DEG = 60.0
MAX_HELD_ATTITUDE_ERROR_DEG = 10.0
MAX_HELD_YAW_RATE_ERROR_RAD_S = 1.0
#: The largest tilt may exceed the largest commanded roll or pitch by this much (deg).
TILT_MARGIN_DEG = 15.0
TAKE_OFF_M = 0.5
ALTITUDE_BAND_M = 0.3
REACH_S = 6.0
#: The altitude is judged held from this long after it was first reached (s).
SETTLE_S = 1.0
STEP_REACH_FRACTION = 0.9
STEP_REACH_S = 1.0
MAX_OVERSHOOT = 0.4
FINAL_WINDOW_S = 0.5
FINAL_TOLERANCE = 0.2
#: A step's final value is judged when the set-point is held at least this long (s).
MIN_HELD_FOR_FINAL_S = 2.0
MAX_DRIFT_M = 2.0
#: A pass-through command's answer: the body rate's mean change over this window after the
#: command (s), in the command's direction, at least :data:`MIN_ANSWER_RAD_S`.
ANSWER_WINDOW_S = (0.1, 0.5)
MIN_ANSWER_RAD_S = 0.02
#: Airborne: more than this above the ground (m).
AIRBORNE_M = 0.05

_SIGNAL_COLUMN = {
    "roll": ("euler_rad", 0),
    "pitch": ("euler_rad", 1),
    "yaw_rate": ("rates_rad_s", 2),
}
_SIGNAL_UNIT = {"roll": "rad", "pitch": "rad", "yaw_rate": "rad/s"}


@dataclass(frozen=True)
class Criterion:
    """One measured criterion: ``value`` (``None``: never happened, e.g. a level never
    reached) against ``limit`` in ``unit``; ``at_least`` when the value must reach the limit
    rather than stay under it. ``judged`` False: reported only (drift under wind).
    ``fails_as`` is the verdict a failure gives."""

    name: str
    value: float | None
    limit: float
    unit: str
    passed: bool
    at_least: bool = False
    judged: bool = True
    fails_as: str = "lost-control"

    def to_json(self) -> dict[str, Any]:
        """``{name, value, limit, unit, passed, judged}`` (``value`` None when not measured)."""
        return {
            "name": self.name,
            "value": None if self.value is None else float(self.value),
            "limit": float(self.limit),
            "unit": self.unit,
            "passed": bool(self.passed),
            "judged": bool(self.judged),
        }

    def describe(self) -> str:
        """One line: ``name: value unit (limit <= L unit)``."""
        value = "never" if self.value is None else f"{format_number(self.value)} {self.unit}"
        sign = ">=" if self.at_least else "<="
        limit = f"{sign} {format_number(self.limit)} {self.unit}".strip()
        return f"{self.name}: {value.strip()} (limit {limit})"


@dataclass(frozen=True)
class Verdict:
    """The verdict (one of :data:`VERDICTS`), its reason (one line, ``None`` when it flew) and
    every criterion measured."""

    verdict: str
    reason: str | None
    criteria: tuple[Criterion, ...]


def format_number(x: float) -> str:
    """Three significant digits (whole numbers from 10,000); below 1e-4 in size, ``0`` (float
    noise of a quantity that did not move); never ``-0``.

    >>> format_number(0.012345), format_number(-7e-9), format_number(123456.7)
    ('0.0123', '0', '123457')
    """
    if abs(x) < 1e-4:
        return "0"
    return f"{x:.3g}" if abs(x) < 1e4 else f"{x:.0f}"


def _crit(
    name: str, value: float | None, limit: float, unit: str, *, at_least: bool = False,
    judged: bool = True, fails_as: str = "lost-control",
) -> Criterion:  # fmt: skip
    if value is None or not math.isfinite(value):
        passed = False
        value = None
    else:
        passed = value >= limit if at_least else value <= limit
    return Criterion(name, value, limit, unit, passed or not judged, at_least, judged, fails_as)


def held_max(y: NDArray[np.float64], window: int) -> float:
    """The largest value ``y`` stays at or above for ``window`` consecutive samples: the
    maximum over windows of the window's minimum (0 for an empty array; the plain minimum of
    ``y`` when it is shorter than the window).

    >>> held_max(np.array([0.0, 5.0, 6.0, 1.0, 7.0]), 2)
    5.0
    """
    if y.size == 0:
        return 0.0
    if y.size <= window:
        return float(np.min(y))
    view = np.lib.stride_tricks.sliding_window_view(y, window)
    return float(view.min(axis=1).max())


def _segments(events: Sequence[Event], kind: str, t_end: float) -> list[tuple[Event, float]]:
    """Each event of ``kind`` with the time the next one (or the end) comes."""
    chosen = [e for e in events if e.kind == kind]
    return [(e, chosen[i + 1].t_s if i + 1 < len(chosen) else t_end) for i, e in enumerate(chosen)]


def _offboard_changes(events: Sequence[Event]) -> list[float]:
    return [e.t_s for e in events if e.kind == "offboard"]


def judge(
    arrays: Mapping[str, NDArray[Any]],
    scenario: Scenario,
    *,
    rate_hz: float,
    crash_reason: str | None,
    crash_t_s: float | None,
    refused: str | None,
    windy: bool,
) -> Verdict:
    """Judge one flight.

    Parameters
    ----------
    arrays
        The trace (:class:`~flightmix.sim.SimResult` arrays: ``t_s`` (N,), ``position_m``
        (N, 3) NED, ``quaternion`` (N, 4), ``euler_rad`` (N, 3), ``rates_rad_s`` (N, 3),
        ``setpoint`` (N, 3) roll (rad), pitch (rad), yaw rate (rad/s) or NaN, ``armed`` (N,)).
    scenario
        The scenario flown (its events give the altitude targets and step markers).
    rate_hz
        Control rate (Hz): the samples per second of the trace.
    crash_reason, crash_t_s
        The physics' crash, if any.
    refused
        Why the board refused to arm, when the scenario asked it to and it did not.
    windy
        Wind or gusts blew during the flight: drift is then reported, not judged.
    """
    t = arrays["t_s"]
    t_end = float(t[-1] + 1.0 / rate_hz) if t.size else 0.0
    pos = arrays["position_m"]
    airborne = -pos[:, 2] > AIRBORNE_M
    started_high = bool(t.size) and bool(airborne[0])
    if not arrays["armed"].any() and not started_high and refused is None:
        return Verdict(
            "not-applicable",
            "nothing was flown: the scenario never arms the board and starts on the ground",
            (),
        )
    crits: list[Criterion] = []
    if refused is not None:
        crits.append(Criterion("armed", 0.0, 1.0, "", False, True, True, "did-not-take-off"))
    crits.extend(_stability_criteria(arrays, scenario, airborne, rate_hz))
    crits.extend(_altitude_criteria(t, pos, scenario.events, t_end, started_high))
    changes = _offboard_changes(scenario.events)
    for e in scenario.events:
        if e.kind != "step" or e.t_s >= t_end:
            continue
        crits.extend(_step_criteria(t, arrays, e, changes, t_end))
    crits.extend(_answer_criteria(t, arrays["rates_rad_s"], scenario.events, t_end))
    crits.extend(_drift_criteria(arrays, airborne, windy))
    return _verdict_of(crits, crash_reason, crash_t_s, refused)


def _stability_criteria(
    arrays: Mapping[str, NDArray[Any]],
    scenario: Scenario,
    airborne: NDArray[np.bool_],
    rate_hz: float,
) -> list[Criterion]:
    """The body rate and tilt held (the tilt unless the scenario allows any attitude), and,
    while airborne with angle or yaw-rate set-points, the errors held and the largest tilt."""
    tilt = tilt_rad(arrays["quaternion"])
    rates = arrays["rates_rad_s"]
    sp = arrays["setpoint"]
    eul = arrays["euler_rad"]
    held = max(1, round(HELD_S * rate_hz))
    err_held = max(1, round(ERROR_HELD_S * rate_hz))
    crits = [
        _crit(
            f"body rate held for {HELD_S:g} s",
            held_max(np.linalg.norm(rates, axis=1), held),
            MAX_HELD_RATE_RAD_S,
            "rad/s",
        )
    ]
    if scenario.allow_tilt:
        return crits
    crits.append(
        _crit(
            f"tilt held for {HELD_S:g} s",
            math.degrees(held_max(tilt, held)),
            MAX_HELD_TILT_DEG,
            "deg",
        )
    )
    angle_rows = airborne & np.isfinite(sp[:, 0])
    if angle_rows.any():
        err = np.where(
            angle_rows,
            np.maximum(np.abs(eul[:, 0] - sp[:, 0]), np.abs(eul[:, 1] - sp[:, 1])),
            0.0,
        )
        crits.append(
            _crit(
                f"attitude error held for {ERROR_HELD_S:g} s",
                math.degrees(held_max(np.nan_to_num(err), err_held)),
                MAX_HELD_ATTITUDE_ERROR_DEG,
                "deg",
            )
        )
        commanded = float(np.max(np.maximum(np.abs(sp[angle_rows, 0]), np.abs(sp[angle_rows, 1]))))
        crits.append(
            _crit(
                "largest tilt while airborne",
                math.degrees(float(tilt[airborne].max())),
                math.degrees(commanded) + TILT_MARGIN_DEG,
                "deg",
            )
        )
    yaw_rows = airborne & np.isfinite(sp[:, 2])
    if yaw_rows.any():
        yerr = np.where(yaw_rows, np.abs(rates[:, 2] - np.nan_to_num(sp[:, 2])), 0.0)
        crits.append(
            _crit(
                f"yaw-rate error held for {ERROR_HELD_S:g} s",
                held_max(yerr, err_held),
                MAX_HELD_YAW_RATE_ERROR_RAD_S,
                "rad/s",
            )
        )
    return crits


def _altitude_criteria(
    t: NDArray[np.float64],
    pos: NDArray[np.float64],
    events: Sequence[Event],
    t_end: float,
    started_high: bool,
) -> list[Criterion]:
    """Each altitude target's highest point (from the ground), time to reach and hold."""
    height = -(pos[:, 2] - pos[0, 2]) if t.size else np.zeros(0)
    altitude = -pos[:, 2]
    crits: list[Criterion] = []
    arm_t = next((e.t_s for e in events if e.kind == "arm"), 0.0)
    for e, until in _segments(events, "altitude", t_end):
        target = e.data.get("altitude_m")
        if target is None:
            continue
        target = float(target)
        start = max(e.t_s, arm_t)
        rows = (t >= start) & (t < until)
        if target >= TAKE_OFF_M and not started_high:
            top = float(height[rows].max()) if rows.any() else 0.0
            crits.append(
                _crit(
                    "highest point",
                    top,
                    TAKE_OFF_M,
                    "m",
                    at_least=True,
                    fails_as="did-not-take-off",
                )
            )
        near = rows & (np.abs(altitude - target) <= ALTITUDE_BAND_M)
        reached = float(t[np.argmax(near)] - start) if near.any() else None
        short = until - start < REACH_S and reached is None
        crits.append(
            _crit(
                f"time to reach {target:g} m (within {ALTITUDE_BAND_M:g} m)"
                + (" (too short a flight to judge)" if short else ""),
                reached,
                REACH_S,
                "s",
                judged=not short,
            )
        )
        if reached is not None:
            after = rows & (t >= start + reached + SETTLE_S)
            if after.any():
                dev = float(np.abs(altitude[after] - target).max())
                crits.append(
                    _crit(
                        f"altitude off {target:g} m from {SETTLE_S:g} s after reaching it",
                        dev,
                        ALTITUDE_BAND_M,
                        "m",
                    )
                )
    return crits


def _drift_criteria(
    arrays: Mapping[str, NDArray[Any]], airborne: NDArray[np.bool_], windy: bool
) -> list[Criterion]:
    """The horizontal drift at the end, when every angle set-point flown was level (judged in
    still air only)."""
    sp, pos = arrays["setpoint"], arrays["position_m"]
    angle_rows = airborne & np.isfinite(sp[:, 0])
    level = angle_rows.any() and not np.any(np.abs(sp[angle_rows, :2]) > 0.0)
    if not (level and airborne.any()):
        return []
    drift = float(np.hypot(pos[-1, 0] - pos[0, 0], pos[-1, 1] - pos[0, 1]))
    name = "horizontal drift" + (" (wind: reported, not judged)" if windy else "")
    return [_crit(name, drift, MAX_DRIFT_M, "m", judged=not windy)]


def _verdict_of(
    crits: list[Criterion], crash_reason: str | None, crash_t_s: float | None, refused: str | None
) -> Verdict:
    """The verdict of the criteria: crashed, else the first failure's (did-not-take-off before
    lost-control), else flew."""
    if crash_reason is not None:
        at = "" if crash_t_s is None else f" at t = {crash_t_s:.3f} s"
        return Verdict("crashed", f"{crash_reason}{at}", tuple(crits))
    failed = [c for c in crits if not c.passed]
    for verdict in ("did-not-take-off", "lost-control"):
        first = next((c for c in failed if c.fails_as == verdict), None)
        if first is not None:
            if first.name == "armed" and refused is not None:
                return Verdict(verdict, refused, tuple(crits))
            return Verdict(verdict, first.describe(), tuple(crits))
    return Verdict("flew", None, tuple(crits))


def _step_criteria(
    t: NDArray[np.float64],
    arrays: Mapping[str, NDArray[Any]],
    e: Event,
    changes: Sequence[float],
    t_end: float,
) -> list[Criterion]:
    signal = str(e.data["signal"])
    target = float(e.data["target"])
    name, col = _SIGNAL_COLUMN[signal]
    unit = _SIGNAL_UNIT[signal]
    until = min([c for c in changes if c > e.t_s + 1e-9] + [t_end])
    rows = (t >= e.t_s - 1e-9) & (t < until)
    y = arrays[name][rows, col]
    ts = t[rows]
    label = f"{signal} step {target:+g} {unit} at {e.t_s:g} s"
    if y.size == 0:
        return [_crit(f"{label}: time to {STEP_REACH_FRACTION:.0%}", None, STEP_REACH_S, "s")]
    y0 = float(y[0])
    size = target - y0
    if size == 0.0:
        return []
    frac = (y - y0) / size
    hit = frac >= STEP_REACH_FRACTION
    reach = float(ts[np.argmax(hit)] - e.t_s) if hit.any() else None
    overshoot = max(0.0, float(frac.max()) - 1.0)
    final_rows = ts >= until - FINAL_WINDOW_S
    final = float(np.mean(y[final_rows])) if final_rows.any() else float(y[-1])
    final_err = abs(final - target) / abs(size)
    held = until - e.t_s
    out = [
        _crit(f"{label}: time to {STEP_REACH_FRACTION:.0%}", reach, STEP_REACH_S, "s",
              judged=held >= STEP_REACH_S or reach is not None),
        _crit(f"{label}: overshoot", 100.0 * overshoot, 100.0 * MAX_OVERSHOOT, "%"),
    ]  # fmt: skip
    if held >= MIN_HELD_FOR_FINAL_S:
        out.append(_crit(f"{label}: final error", 100.0 * final_err, 100.0 * FINAL_TOLERANCE, "%"))
    return out


_AXES = ((3, "Qx", "roll", 0), (4, "Qy", "pitch", 1), (5, "Qz", "yaw", 2))


def _answer_criteria(
    t: NDArray[np.float64], rates: NDArray[np.float64], events: Sequence[Event], t_end: float
) -> list[Criterion]:
    """The body rates' answers to pass-through commands (see the module docstring)."""
    out: list[Criterion] = []
    offboard = [e for e in events if e.kind == "offboard" and not e.data.get("stop")]
    previous = [0.0] * 10
    for i, e in enumerate(offboard):
        u = [float(v) for v in e.data.get("u", [0.0] * 10)]
        if int(e.data.get("mode", -1)) != 0:
            previous = [0.0] * 10
            continue
        until = offboard[i + 1].t_s if i + 1 < len(offboard) else t_end
        lo, hi = e.t_s + ANSWER_WINDOW_S[0], min(e.t_s + ANSWER_WINDOW_S[1], until)
        for index, name, axis, col in _AXES:
            new, old = u[index], previous[index]
            if e.t_s <= 0.0 or abs(new) <= abs(old) or new == old:
                continue
            rows = (t >= lo) & (t < hi)
            at = int(np.searchsorted(t, e.t_s - 1e-9))
            label = (
                f"{axis} rate answer to {name} {new - old:+g} at {e.t_s:g} s "
                f"(mean, {ANSWER_WINDOW_S[0]:g}-{ANSWER_WINDOW_S[1]:g} s after)"
            )
            if not rows.any() or at >= t.size:
                out.append(_crit(label, None, MIN_ANSWER_RAD_S, "rad/s", at_least=True))
                continue
            change = float(np.mean(rates[rows, col]) - rates[at, col])
            signed = change if new > old else -change
            out.append(_crit(label, signed, MIN_ANSWER_RAD_S, "rad/s", at_least=True))
        previous = u
    return out
