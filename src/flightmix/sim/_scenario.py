"""Scenarios: what happens during a simulated flight, as a timeline (pure values, no I/O).

A :class:`Scenario` is an initial state, a duration and a sorted tuple of :class:`Event`. The
event kinds (``Event.kind``) and their ``data``:

``arm``, ``disarm``
    An arming request (the board refuses while an error is set) or a disarm.
``rc``
    The RC transmitter from now on: ``us`` (pulse per channel, microseconds), or ``lost: True``
    (frames stop; the firmware's RC-lost path). Frames are sent every control cycle.
``offboard``
    The companion computer's command from now on, sent every control cycle: ``mode`` 0
    pass-through, 1 rates + throttle, 2 angles + yaw rate + throttle; ``u`` (10 values);
    ``valid`` (10 flags); ``stop: True`` ends the stream (it then times out on the board).
``set``
    Parameter changes ``{NAME: value}`` (the controller and mixer see them at once).
``motor``
    ``output`` (the mixer output of a rotor) and ``thrust`` (fraction kept, 0 = failed).
``battery``
    ``voltage_v``: the open-circuit battery voltage from now on.
``wind``
    ``velocity_m_s`` (NED): steady wind from now on.
``gust``
    ``velocity_m_s`` (NED, peak) over ``duration_s``, a ``1 - cos`` profile added to the wind.
``altitude``
    ``altitude_m``: the altitude-hold stand-in for the companion computer holds this height
    (it writes only the offboard throttle; outside the firmware). ``None`` turns it off.
``step``
    A marker for the metrics (rise time, overshoot): ``signal`` (``roll``, ``pitch`` or
    ``yaw_rate``) and ``target``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any

from flightmix.errors import ScenarioError
from flightmix.model import DEFAULT_AIR_DENSITY

EVENT_KINDS: tuple[str, ...] = (
    "arm",
    "disarm",
    "rc",
    "offboard",
    "set",
    "motor",
    "battery",
    "wind",
    "gust",
    "altitude",
    "step",
)

#: What a scenario is for (``Scenario.vehicle``).
VEHICLE_CLASSES: tuple[str, ...] = ("multirotor", "fixed-wing", "any")

#: How a scenario starts (``Scenario.start``).
STARTS: tuple[str, ...] = ("given", "trimmed-glide")

#: RC pulses of the built-in scenarios: sticks centred, throttle stick full (with the default
#: TAKE_MIN_THR = 1 a lower RC throttle would win over the offboard throttle), switches off.
NEUTRAL_RC_US: tuple[int, ...] = (1500, 1500, 2000, 1500, 1000, 1000, 1000, 1000)

#: Offboard mode numbers (the firmware's OFFBOARD_CONTROL modes).
OFFBOARD_MODES: Mapping[str, int] = MappingProxyType({"passthrough": 0, "rate": 1, "angle": 2})


@dataclass(frozen=True)
class Event:
    """One thing that happens at ``t_s`` (s from the start); see the module docstring."""

    t_s: float
    kind: str
    data: Mapping[str, Any] = field(default_factory=dict)
    label: str = ""

    def describe(self) -> str:
        """A short label for plots and reports."""
        if self.label:
            return self.label
        if self.kind == "motor":
            return f"output {self.data.get('output')} thrust x{self.data.get('thrust')}"
        if self.kind == "step":
            return f"{self.data.get('signal')} step {self.data.get('target'):+g}"
        return self.kind


@dataclass(frozen=True)
class InitialState:
    """Where the vehicle starts: NED position (m), NED velocity (m/s), roll/pitch/yaw (rad),
    body rates (rad/s). ``position_m[2] = 0`` is on the ground."""

    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    velocity_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    euler_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rates_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Scenario:
    """A flight to simulate.

    Attributes
    ----------
    name
        For reports.
    duration_s
        How long to fly.
    initial
        The initial state.
    events
        Sorted by time (stable).
    allow_tilt
        When True, tilting past 90 degrees is not a crash (aerobatics).
    vehicle
        What it is for (:data:`VEHICLE_CLASSES`): ``multirotor`` (it needs lift rotors; a
        quadplane flies it on them), ``fixed-wing`` (it needs an aero block), or ``any``.
    start
        ``given``: from ``initial``; ``trimmed-glide``: the simulator replaces ``initial`` by
        the airframe's trimmed glide (wings level, 200 m up, the speed and angle of attack at
        which lift and drag balance the weight and the pitching moment is zero) with every
        propeller stopped (:func:`flightmix.sim._start.trimmed_glide`).
    field_altitude_m, firmware_air_density, firmware_battery_v
        What the firmware measures (not the physics): the ground's altitude above sea level
        (m), from which its barometer gives the air density of the standard atmosphere
        (:func:`air_density_at`; rosflight_sim's origin is 1387 m up: 1.070 kg/m^3), or that
        air density directly (kg/m^3; give one of the two); and the battery voltage it reads
        (V, constant). ``None``: the mixer and controller use the airframe's ``air_density``
        and the simulated battery's terminal voltage (the default). The physics keeps the
        airframe's air density and battery either way.
    """

    name: str
    duration_s: float = 10.0
    initial: InitialState = field(default_factory=InitialState)
    events: tuple[Event, ...] = ()
    allow_tilt: bool = False
    vehicle: str = "any"
    start: str = "given"
    field_altitude_m: float | None = None
    firmware_air_density: float | None = None
    firmware_battery_v: float | None = None

    def __post_init__(self) -> None:
        if self.start not in STARTS:
            raise ScenarioError(f"start: expected one of {', '.join(STARTS)}, got {self.start!r}")
        if self.vehicle not in VEHICLE_CLASSES:
            raise ScenarioError(
                f"vehicle: expected one of {', '.join(VEHICLE_CLASSES)}, got {self.vehicle!r}"
            )
        if not self.duration_s > 0.0 or self.duration_s > 3600.0:
            raise ScenarioError(
                f"duration_s: expected a positive number of seconds up to 3600, got "
                f"{self.duration_s!r}"
            )
        for i, e in enumerate(self.events):
            if e.kind not in EVENT_KINDS:
                raise ScenarioError(
                    f"events[{i}]: unknown kind {e.kind!r} (kinds: {', '.join(EVENT_KINDS)})"
                )
            if not e.t_s >= 0.0:
                raise ScenarioError(f"events[{i}].t_s: expected a time >= 0, got {e.t_s!r}")
        ordered = tuple(sorted(self.events, key=lambda e: e.t_s))
        object.__setattr__(self, "events", ordered)
        if self.field_altitude_m is not None and self.firmware_air_density is not None:
            raise ScenarioError(
                "field_altitude_m, firmware_air_density: give one (the firmware's air density "
                "comes from the field altitude, or is given), not both"
            )
        if self.field_altitude_m is not None and not (
            -500.0 <= self.field_altitude_m <= MAX_FIELD_ALTITUDE_M
        ):
            raise ScenarioError(
                f"field_altitude_m: expected -500..{MAX_FIELD_ALTITUDE_M:g} m above sea level, "
                f"got {self.field_altitude_m!r}"
            )
        for label, value, unit in (
            ("firmware_air_density", self.firmware_air_density, "kg/m^3"),
            ("firmware_battery_v", self.firmware_battery_v, "V"),
        ):
            if value is not None and not (math.isfinite(value) and value > 0.0):
                raise ScenarioError(f"{label}: expected a positive number ({unit}), got {value!r}")

    def sensed_air_density(self, default: float) -> float:
        """The air density (kg/m^3) the firmware uses: ``firmware_air_density``, else the one
        at ``field_altitude_m``, else ``default`` (the airframe's)."""
        if self.firmware_air_density is not None:
            return float(self.firmware_air_density)
        if self.field_altitude_m is not None:
            return air_density_at(self.field_altitude_m)
        return float(default)

    def with_duration(self, duration_s: float) -> Scenario:
        """The same scenario flown for ``duration_s``."""
        return replace(self, duration_s=duration_s)


#: The highest field altitude a scenario takes (m above sea level).
MAX_FIELD_ALTITUDE_M = 11000.0


def air_density_at(altitude_m: float) -> float:
    """The air density (kg/m^3) the firmware's barometer gives at ``altitude_m`` (m above sea
    level): the standard-atmosphere pressure ``P = 101325 (1 - 2.25577e-5 h)^5.25588`` Pa, and
    the firmware's ``rho = 1.225 (P / 101325)^0.8097``.

    >>> round(air_density_at(0.0), 4), round(air_density_at(1387.0), 3)
    (1.225, 1.07)
    """
    ratio = (1.0 - 2.25577e-5 * float(altitude_m)) ** 5.25588
    return float(DEFAULT_AIR_DENSITY * ratio**0.8097)


def offboard_angle(t_s: float, roll: float, pitch: float, yaw_rate: float) -> Event:
    """Offboard mode 2 (roll, pitch, yaw rate, throttle); the throttle comes from the
    altitude hold, so it starts at 0 here."""
    u = [0.0, 0.0, 0.0, roll, pitch, yaw_rate, 0.0, 0.0, 0.0, 0.0]
    return Event(t_s, "offboard", {"mode": 2, "u": u, "valid": [True] * 10})


#: The built-in scenarios that start on the ground start on slightly uneven ground (roll
#: +0.01 rad, pitch -0.01 rad), so that a set-up that cannot hold its attitude (swapped motors,
#: a reversed gain) shows itself at lift-off instead of balancing on a perfect equilibrium.
GROUND_TILT = InitialState(euler_rad=(0.01, -0.01, 0.0))


def _hover_events(t0: float = 0.0) -> list[Event]:
    return [
        Event(t0, "rc", {"us": list(NEUTRAL_RC_US)}),
        offboard_angle(t0, 0.0, 0.0, 0.0),
        Event(t0, "altitude", {"altitude_m": 2.0}),
        Event(t0 + 0.05, "arm", {}),
    ]


def hover() -> Scenario:
    """Offboard angle mode at zero attitude, armed on the ground, climbs to and holds 2 m."""
    return Scenario(
        "hover", initial=GROUND_TILT, events=tuple(_hover_events()), vehicle="multirotor"
    )


def attitude_step(axis: str) -> Scenario:
    """Hover for 2 s, then a step of +0.2 rad in roll or pitch, or +0.5 rad/s of yaw rate,
    held to the end."""
    events = _hover_events()
    t = 2.0
    if axis == "roll":
        events += [
            offboard_angle(t, 0.2, 0.0, 0.0),
            Event(t, "step", {"signal": "roll", "target": 0.2}),
        ]
    elif axis == "pitch":
        events += [
            offboard_angle(t, 0.0, 0.2, 0.0),
            Event(t, "step", {"signal": "pitch", "target": 0.2}),
        ]
    elif axis == "yaw":
        events += [
            offboard_angle(t, 0.0, 0.0, 0.5),
            Event(t, "step", {"signal": "yaw_rate", "target": 0.5}),
        ]
    else:
        raise ScenarioError(f"attitude step: expected roll, pitch or yaw, got {axis!r}")
    return Scenario(
        f"{axis}-step", initial=GROUND_TILT, events=tuple(events), vehicle="multirotor"
    )


def drop() -> Scenario:
    """Disarmed, released at rest 20 m up."""
    return Scenario("drop", initial=InitialState(position_m=(0.0, 0.0, -20.0)))


def motor_failure(output: int = 0, t_s: float = 3.0) -> Scenario:
    """Hover, then mixer output ``output`` stops at ``t_s``."""
    events = [*_hover_events(), Event(t_s, "motor", {"output": output, "thrust": 0.0})]
    return Scenario(
        "motor-failure", initial=GROUND_TILT, events=tuple(events), vehicle="multirotor"
    )


#: The fixed-wing steps: the pass-through command (normalised, -1..1 full deflection) on one
#: axis, held for ``FIXED_WING_PULSE_S`` from ``FIXED_WING_STEP_T_S``.
FIXED_WING_STEP = 0.2
FIXED_WING_STEP_T_S = 1.0
FIXED_WING_PULSE_S = 0.5
#: RC pulses of the fixed-wing scenarios: sticks centred, throttle stick low, switches off.
GLIDE_RC_US: tuple[int, ...] = (1500, 1500, 1000, 1500, 1000, 1000, 1000, 1000)


def passthrough(t_s: float, u: Sequence[float]) -> Event:
    """Offboard mode 0 (pass-through): ``u`` (10 values) goes to the mixer as it is."""
    return Event(t_s, "offboard", {"mode": 0, "u": [float(v) for v in u], "valid": [True] * 10})


def fixed_wing_step(axis: str) -> Scenario:
    """From the trimmed glide (propeller stopped), a pass-through pulse of
    :data:`FIXED_WING_STEP` on ``axis`` (``roll``: Qx, the ailerons; ``pitch``: Qy, the
    elevator; ``yaw``: Qz, the rudder) at 1 s for 0.5 s, flown as the firmware flies a fixed
    wing (no attitude loop). Judged by the body rate's answer (sign and size)."""
    index = {"roll": 3, "pitch": 4, "yaw": 5}.get(axis)
    if index is None:
        raise ScenarioError(f"fixed-wing step: expected roll, pitch or yaw, got {axis!r}")
    zero = [0.0] * 10
    pulse = list(zero)
    pulse[index] = FIXED_WING_STEP
    t = FIXED_WING_STEP_T_S
    events = (
        Event(0.0, "rc", {"us": list(GLIDE_RC_US)}),
        passthrough(0.0, zero),
        passthrough(t, pulse),
        passthrough(t + FIXED_WING_PULSE_S, zero),
    )
    return Scenario(
        f"fw-{axis}-step", duration_s=4.0, events=events, vehicle="fixed-wing",
        start="trimmed-glide",
    )  # fmt: skip


BUILTIN: Mapping[str, Any] = MappingProxyType(
    {
        "hover": hover,
        "roll-step": lambda: attitude_step("roll"),
        "pitch-step": lambda: attitude_step("pitch"),
        "yaw-step": lambda: attitude_step("yaw"),
        "drop": drop,
        "motor-failure": motor_failure,
        "fw-roll-step": lambda: fixed_wing_step("roll"),
        "fw-pitch-step": lambda: fixed_wing_step("pitch"),
        "fw-yaw-step": lambda: fixed_wing_step("yaw"),
    }
)


def builtin_scenario(name: str) -> Scenario:
    """A built-in scenario by name (:data:`BUILTIN`)."""
    try:
        return BUILTIN[name]()  # type: ignore[no-any-return]
    except KeyError:
        from flightmix.textio import close_matches

        near = close_matches(name, BUILTIN, n=1, cutoff=0.6)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise ScenarioError(
            f"unknown scenario {name!r}{hint} (built-in: {', '.join(BUILTIN)}; or a YAML file)"
        ) from None
