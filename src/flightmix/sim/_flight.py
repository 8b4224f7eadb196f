"""One simulated run's board, mixer and vehicle (:class:`Flight`), and what the scenario's
events do to them as the cycles reach them: arm and disarm, RC frames, offboard commands,
parameter changes (the mixer rebuilt), motor faults, battery, wind and gusts, the altitude hold's
target."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import ScenarioError
from flightmix.firmware import Mixer
from flightmix.model import Vehicle
from flightmix.model import _actuator_tables as tb
from flightmix.params import ParamSet
from flightmix.sim import _physics as ph
from flightmix.sim._allocation import MotorAllocator
from flightmix.sim._altitude_hold import AltitudeHold
from flightmix.sim._board import BoardController
from flightmix.sim._scenario import Event, Scenario

__all__ = ["Flight", "apply_events_until", "blow_gusts"]

#: The arrays the compiled mixing loop takes (:meth:`flightmix.firmware.Mixer.kernel_inputs`).
KernelInputs = tuple[
    NDArray[np.float32],
    NDArray[np.int8],
    NDArray[np.int8],
    NDArray[np.float32],
    NDArray[np.int32],
    NDArray[np.float32],
]
#: An offboard command as the board takes it: mode, the six values, which are valid.
Offboard = tuple[int, list[float], list[bool]]


@dataclass
class Flight:
    """One run's board, mixer and vehicle, and what the scenario's events change on them."""

    scenario: Scenario
    mixer: Mixer
    pset: ParamSet
    #: Every board parameter as a float (updated by ``set`` events).
    values: dict[str, float]
    board: BoardController
    allocator: str
    motors: MotorAllocator | None
    rho_mixer: float
    sensed_batt: float | None
    vehicle: Vehicle
    #: The vehicle's inertia tensor (kg m^2) and its inverse, contiguous for the kernel.
    inertia: NDArray[np.float64]
    inertia_inv: NDArray[np.float64]
    #: The kernel's parameter vector (``physics.P_*``: battery, wind, crash box, ...).
    par: NDArray[np.float64]
    #: Thrust factor of each rotor (1 intact, 0 stopped).
    health: NDArray[np.float64]
    warnings: list[str]
    hold: AltitudeHold | None = None
    kernel: KernelInputs = field(init=False)
    #: The index of the next scenario event to apply (its time: :attr:`next_t`).
    next_event: int = 0
    rc_us: tuple[int, ...] | None = None
    rc_lost: bool = False
    offboard: Offboard | None = None
    base_wind: list[float] = field(default_factory=list)
    #: ``(start s, duration s, peak NED m/s)`` of the gusts blowing.
    gusts: list[tuple[float, float, list[float]]] = field(default_factory=list)
    happened: list[tuple[float, str]] = field(default_factory=list)
    #: ``(cycle, setpoint)`` whenever the offboard setpoint changes.
    sp_changes: list[tuple[int, tuple[float, float, float]]] = field(default_factory=list)
    wanted_arm: bool = False
    refused: str | None = None

    def __post_init__(self) -> None:
        self.kernel = self.mixer.kernel_inputs()

    @property
    def next_t(self) -> float:
        """When the next event happens (s; infinity when none is left)."""
        events = self.scenario.events
        return events[self.next_event].t_s if self.next_event < len(events) else math.inf


def _arm(flight: Flight, t: float) -> None:
    """An ``arm`` event: the board arms, or refuses (remembered, and a warning)."""
    flight.wanted_arm = True
    mixer, board = flight.mixer, flight.board
    why = board.arm() if not mixer.init_errors else "; ".join(mixer.init_errors)
    if why is not None:
        if board.errors & 0x80:
            why += (
                f" (FAILSAFE_THR = {flight.values.get('FAILSAFE_THR', -1.0):g} is "
                "outside 0..1: set it, e.g. --set FAILSAFE_THR=0.3)"
            )
        flight.refused = why if why.startswith("refusing") else f"refusing to arm: {why}"
        flight.warnings.append(f"t = {t:.3f} s: {flight.refused}")


def _offboard(flight: Flight, data: Mapping[str, Any], k: int) -> None:
    """An ``offboard`` event at cycle ``k``: a new command (the altitude hold keeps its
    throttle) or ``stop``; the setpoint it commands is recorded."""
    if data.get("stop"):
        flight.offboard = None
        flight.sp_changes.append((k, (math.nan, math.nan, math.nan)))
        return
    u = [float(v) for v in data["u"]]
    assert flight.hold is not None
    if flight.hold.target_m is not None and flight.offboard is not None:
        u[2] = flight.offboard[1][2]
    mode = int(data["mode"])
    flight.offboard = (mode, u, [bool(v) for v in data["valid"]])
    if mode == 2:
        flight.sp_changes.append((k, (u[3], u[4], u[5])))
    elif mode == 1:
        flight.sp_changes.append((k, (math.nan, math.nan, u[5])))
    else:
        flight.sp_changes.append((k, (math.nan, math.nan, math.nan)))


def _set_params(flight: Flight, data: Mapping[str, Any]) -> None:
    """A ``set`` event: the board takes the new values and the mixer is rebuilt on them (an
    allocator too, told of the motors already stopped)."""
    changes = {str(name): float(v) for name, v in data.items()}
    flight.pset = flight.pset.updated(changes)
    flight.values.update(changes)
    flight.board.set_params(changes)
    flight.mixer = Mixer(flight.pset)
    flight.kernel = flight.mixer.kernel_inputs()
    if flight.motors is not None:  # the new mixer's vehicle, told of stopped motors
        flight.motors = MotorAllocator(flight.allocator, flight.mixer, flight.rho_mixer)
        rotors, health = flight.vehicle.rotors, flight.health
        for i in range(flight.vehicle.n_rotors):
            if health[i] == 0.0:
                flight.motors.set_thrust(int(rotors[i, tb.R_OUT]), 0.0)


def _motor_fault(flight: Flight, e: Event) -> None:
    """A ``motor`` event: the rotors on the output lose thrust (the allocator is told).

    Raises
    ------
    ScenarioError
        No rotor is on that output.
    """
    out = int(e.data["output"])
    rotors = flight.vehicle.rotors
    hit = [i for i in range(flight.vehicle.n_rotors) if int(rotors[i, tb.R_OUT]) == out]
    if not hit:
        raise ScenarioError(f"motor fault at {e.t_s:g} s: no rotor on output {out}")
    for i in hit:
        flight.health[i] = float(e.data["thrust"])
    if flight.motors is not None:
        flight.motors.set_thrust(out, float(e.data["thrust"]))


def _apply_event(flight: Flight, e: Event, k: int, t: float) -> None:
    """Apply the scenario event ``e`` at cycle ``k`` (time ``t``, s)."""
    flight.happened.append((e.t_s, e.describe()))
    kind, data = e.kind, e.data
    if kind == "arm":
        _arm(flight, t)
    elif kind == "disarm":
        flight.board.disarm()
    elif kind == "rc":
        flight.rc_lost = bool(data.get("lost", False))
        if not flight.rc_lost:
            flight.rc_us = tuple(int(v) for v in data["us"])
    elif kind == "offboard":
        _offboard(flight, data, k)
    elif kind == "set":
        _set_params(flight, data)
    elif kind == "motor":
        _motor_fault(flight, e)
    elif kind == "battery":
        flight.par[ph.P_BATT_V] = float(data["voltage_v"])
    elif kind == "wind":
        flight.base_wind = [float(v) for v in data["velocity_m_s"]]
        flight.par[ph.P_WIND : ph.P_WIND + 3] = flight.base_wind
    elif kind == "gust":
        peak = [float(v) for v in data["velocity_m_s"]]
        flight.gusts.append((e.t_s, float(data["duration_s"]), peak))
    elif kind == "altitude":
        target = data.get("altitude_m")
        assert flight.hold is not None
        flight.hold.target_m = None if target is None else float(target)


def apply_events_until(flight: Flight, k: int, t: float) -> float:
    """Apply the scenario's events due by cycle ``k`` (time ``t``, s); the next one's time."""
    events = flight.scenario.events
    while flight.next_event < len(events) and events[flight.next_event].t_s <= t + 1e-9:
        e = events[flight.next_event]
        flight.next_event += 1
        _apply_event(flight, e, k, t)
    return flight.next_t


def blow_gusts(flight: Flight, t: float) -> None:
    """The wind at ``t``: the steady wind plus each gust's (1 - cos) profile; gusts that are
    over are dropped."""
    wind = list(flight.base_wind)
    for t0, dur, peak in flight.gusts:
        if t0 <= t <= t0 + dur:
            f = 0.5 * (1.0 - math.cos(2.0 * math.pi * (t - t0) / dur))
            for j in range(3):
                wind[j] += f * peak[j]
    flight.par[ph.P_WIND : ph.P_WIND + 3] = wind
    flight.gusts = [g for g in flight.gusts if t <= g[0] + g[1]]
