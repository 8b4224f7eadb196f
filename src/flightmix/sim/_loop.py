"""The simulation loop, as the board runs it: controller and mixer at the IMU rate, physics at a
multiple of it (RK4), scenario events in between.

One control cycle ``k`` at ``t = k / rate_hz``: the scenario's events up to ``t`` are applied;
the estimate (truth, or truth with gyro noise, bias and delay) goes to the board's controller
path (:mod:`flightmix.sim._board`), which runs the controller on the command muxed in the
previous cycle (the firmware's one-iteration latency) and then muxes the new RC frame and
offboard message; the output goes through the firmware-equivalent mixer (the compiled loop of
:mod:`flightmix.firmware._kernel`, with the sensed battery voltage), and the rigid body is
integrated over the cycle in ``substeps`` RK4 steps with the outputs held, each motor and servo
driven by the whole-microsecond pulse width the board emits (as the ESC reads it). With
``allocator=NAME`` another strategy drives the motor outputs (:mod:`flightmix.sim._allocation`).

The board's clock has been running :data:`BOOT_US` when the scenario starts (past the
firmware's start-up override window of RC_OVRD_LAG_T = 1 s).

:func:`simulate` runs in named steps: the options checked (:func:`_clock`), the board, mixer
and vehicle set up (:func:`_prepared`), the cycles flown (:func:`_fly`, with the scenario's
events applied by :func:`_apply_event`), and the trace judged (:func:`_result`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.design import Airframe
from flightmix.errors import SimError
from flightmix.firmware import Mixer, OutputType
from flightmix.firmware import _kernel as fk
from flightmix.model import Vehicle
from flightmix.model import _actuator_tables as tb
from flightmix.params import ParamSet
from flightmix.sim import _cycle as cy
from flightmix.sim import _physics as ph
from flightmix.sim._allocation import FIRMWARE, MotorAllocator, check_allocator_name
from flightmix.sim._altitude_hold import AltitudeHold, thrust_table
from flightmix.sim._attitude import euler_from_quaternion
from flightmix.sim._board import board_controller
from flightmix.sim._flight import Flight, apply_events_until, blow_gusts
from flightmix.sim._result import SensorModel, SimResult
from flightmix.sim._scenario import Event, Scenario
from flightmix.sim._start import initial_state, starting_point
from flightmix.sim._vehicle import kernel_params, sim_vehicle
from flightmix.sim._verdict import judge

__all__ = ["BOOT_US", "CRASH_BOX_M", "CRASH_IMPACT_M_S", "DEFAULT_SUBSTEPS", "simulate"]

#: Board clock at the start of a scenario, microseconds.
BOOT_US = 2_000_000
#: Crash rules: ground impact faster than this (m/s) ...
CRASH_IMPACT_M_S = 2.0
#: ... or leaving a box of this half-width around the start (m).
CRASH_BOX_M = 1000.0
#: Default physics steps per control cycle (500 Hz control -> 1 kHz RK4).
DEFAULT_SUBSTEPS = 2


@dataclass(frozen=True)
class _Clock:
    """The rates of one run: control cycles, RK4 steps, RC frames and offboard messages."""

    rate_hz: float
    substeps: int
    #: An RC frame every ``rc_every`` cycles, an offboard message every ``off_every``.
    rc_every: int
    off_every: int
    n_steps: int

    @property
    def dt(self) -> float:
        """One control cycle, s."""
        return 1.0 / self.rate_hz

    @property
    def dt_us(self) -> int:
        """One control cycle on the board's clock, whole microseconds."""
        return round(1e6 / self.rate_hz)


@dataclass(frozen=True)
class _Flown:
    """What the cycles left: the trace rows flown and, if it crashed, why and when."""

    trace: NDArray[np.float64]
    armed: NDArray[np.bool_]
    rows: int
    crash_reason: str | None
    crash_t_s: float | None


class _Sensing:
    """What the controller sees instead of the truth (:class:`SensorModel`): the gyro's noise
    and bias and the delay, with their random draws and history. :func:`_fly` reads it each
    cycle: roll and pitch of the true attitude, the rates with the noise and bias, the whole
    estimate ``delay`` cycles late."""

    def __init__(self, sensors: SensorModel) -> None:
        self.noise = sensors.gyro_noise_rad_s
        self.bias = np.asarray(sensors.gyro_bias_rad_s, dtype=np.float64)
        self.noisy = self.noise > 0.0 or bool(self.bias.any())
        self.delay = sensors.delay_cycles
        self.rng = np.random.default_rng(sensors.seed)
        self.history: list[tuple[float, float, float, float, float]] = []


def _crash_reason(code: int, impact_m_s: float) -> str:
    if code == cy.CRASH_IMPACT:
        return f"ground impact at {impact_m_s:.2f} m/s (above {CRASH_IMPACT_M_S:g})"
    if code == cy.CRASH_TILT:
        return "tilted past 90 degrees"
    if code == cy.CRASH_BOX:
        return f"left the {CRASH_BOX_M:g} m box around the start"
    return "the state is no longer finite"


def _param_values(params: ParamSet | Mapping[str, object] | None) -> ParamSet:
    if params is None:
        return ParamSet.empty()
    if isinstance(params, ParamSet):
        return params
    return ParamSet.from_mapping(params)


def _clock(
    rate_hz: float, substeps: int, rc_rate_hz: float, offboard_rate_hz: float, duration_s: float
) -> _Clock:
    """The run's rates, checked.

    Raises
    ------
    SimError
        A rate or the substeps out of range.
    """
    if not 50.0 <= rate_hz <= 8000.0:
        raise SimError(f"rate_hz: expected 50..8000 Hz, got {rate_hz!r}")
    for label, hz in (("rc_rate_hz", rc_rate_hz), ("offboard_rate_hz", offboard_rate_hz)):
        if not 1.0 <= hz <= rate_hz:
            raise SimError(f"{label}: expected 1 Hz up to rate_hz ({rate_hz:g}), got {hz!r}")
    rc_every = max(1, round(rate_hz / rc_rate_hz))
    off_every = max(1, round(rate_hz / offboard_rate_hz))
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise SimError(f"substeps: expected an integer 1..64, got {substeps!r}")
    n_steps = max(1, round(duration_s * rate_hz))
    return _Clock(rate_hz, substeps, rc_every, off_every, n_steps)


def _rotor_warnings(mixer: Mixer, airframe: Airframe) -> list[str]:
    out = []
    for i, r in enumerate(airframe.rotors):
        t = mixer.output_types[r.output]
        if t != OutputType.MOTOR:
            out.append(
                f"rotor {r.name or i} is on output {r.output}, which the mixer drives as "
                f"{t.label}: it will not spin as a motor"
            )
    for s in airframe.surfaces:
        t = mixer.output_types[s.output]
        if t != OutputType.SERVO:
            out.append(
                f"surface {s.name} is on output {s.output}, which the mixer drives as {t.label}"
            )
    return out


def _hover_physics_only(
    scenario: Scenario, airframe: Airframe, values: Mapping[str, float]
) -> tuple[Scenario, list[str]]:
    """The scenario as flown and the warnings of an airframe without an aero block: a trimmed
    glide becomes a release at rest (any attitude allowed), a fixed wing flies hover physics."""
    warnings = []
    lifts = any(r.axis[2] < -0.5 for r in airframe.rotors)
    if scenario.start == "trimmed-glide" and airframe.aero is None:
        scenario = replace(scenario, allow_tilt=True)
        warnings.append(
            "no aero block: instead of a trimmed glide the vehicle is released at rest 200 m "
            "up, with no aerodynamic damping, so any attitude is allowed: the verdict judges "
            "the sign and size of each surface's answer, not a flight"
        )
    if airframe.aero is None and (values.get("FIXED_WING", 0) or not lifts):
        warnings.append(
            "fixed wing: simulated in hover physics only (no lift and no aerodynamic forces: "
            "the airframe has no aero block for the Beard & McLain model); each surface gives "
            "its torque_per_unit at every airspeed"
        )
    return scenario, warnings


def _prepared(
    params: ParamSet | Mapping[str, object] | Mixer | None,
    airframe: Airframe,
    scenario: Scenario,
    vehicle: Vehicle | None,
    allocator: str,
    wind_ned_m_s: tuple[float, float, float],
) -> tuple[Flight, NDArray[np.float64], NDArray[np.float64]]:
    """The run's board, mixer (built here once, or the one given), vehicle and kernel inputs,
    and the state ``x`` and status it starts from."""
    mixer = params if isinstance(params, Mixer) else Mixer(_param_values(params))
    values = _as_float_map_full(mixer.params)
    veh = vehicle if vehicle is not None else sim_vehicle(airframe)
    sensed_rho: float | None = None
    if scenario.firmware_air_density is not None or scenario.field_altitude_m is not None:
        sensed_rho = scenario.sensed_air_density(airframe.air_density)
    board = board_controller(values, airframe.air_density if sensed_rho is None else sensed_rho)
    rho_mixer = veh.rho if sensed_rho is None else sensed_rho
    motors = None if allocator == FIRMWARE else MotorAllocator(allocator, mixer, rho_mixer)
    warnings = list(mixer.init_warnings) + _rotor_warnings(mixer, airframe.checked())
    scenario, hover_warnings = _hover_physics_only(scenario, airframe, values)
    warnings += hover_warnings
    start = starting_point(scenario, airframe)
    x, st = initial_state(start, veh)
    par = kernel_params(veh, wind_ned_m_s)
    jmat = np.ascontiguousarray(veh.inertia_kg_m2)
    health = np.ones(max(veh.n_rotors, 1))
    flight = Flight(
        scenario=scenario,
        mixer=mixer,
        pset=mixer.params,
        values=values,
        board=board,
        allocator=allocator,
        motors=motors,
        rho_mixer=rho_mixer,
        sensed_batt=scenario.firmware_battery_v,
        vehicle=veh,
        inertia=jmat,
        inertia_inv=np.ascontiguousarray(np.linalg.inv(jmat)),
        par=par,
        health=health,
        warnings=warnings,
        base_wind=[float(v) for v in wind_ned_m_s],
    )
    if scenario.start == "trimmed-glide":
        health[:] = 0.0  # the glide: every propeller stopped
    if motors is not None and motors.secondary_differs(flight.kernel[0]):
        warnings.append(
            f"allocator {allocator}: the secondary mixer is not used (every command is "
            "allocated on the primary mixer's vehicle)"
        )
    thrust_n, throttle = thrust_table(mixer, board, values, veh, flight.sensed_batt, sensed_rho)
    flight.hold = AltitudeHold(thrust_n, throttle, airframe.mass_kg, gravity_m_s2=veh.gravity_m_s2)
    par[ph.P_ALLOW_TILT] = 1.0 if scenario.allow_tilt else 0.0
    par[ph.P_BOX : ph.P_BOX + 3] = start.position_m
    par[ph.P_BOX_HALF] = CRASH_BOX_M
    par[ph.P_IMPACT] = CRASH_IMPACT_M_S
    return flight, x, st


def _fly(
    flight: Flight,
    clock: _Clock,
    x: NDArray[np.float64],
    st: NDArray[np.float64],
    sensing: _Sensing,
    pulse_widths: bool,
) -> _Flown:
    """Fly the control cycles (until the end, or the crash), ``x`` and ``st`` in place."""
    n_steps, substeps, rc_every, off_every = (
        clock.n_steps, clock.substeps, clock.rc_every, clock.off_every
    )  # fmt: skip
    dt, dt_us = clock.dt, clock.dt_us
    dt_sub = dt / substeps
    veh, board, par, health = flight.vehicle, flight.board, flight.par, flight.health
    hold = flight.hold
    assert hold is not None
    rotors, surfaces = veh.rotors, veh.surfaces
    jmat, jinv, rho_mixer, sensed_batt = (
        flight.inertia, flight.inertia_inv, flight.rho_mixer, flight.sensed_batt
    )  # fmt: skip
    trace = np.zeros((n_steps, cy.TRACE_FIXED + veh.n_rotors))
    armed_log = np.zeros(n_steps, dtype=np.bool_)
    u_in = np.zeros((1, 10))
    control, matrix_index = cy.control_cycle_compiled, fk.matrix_index
    noisy, noise, bias, rng = sensing.noisy, sensing.noise, sensing.bias, sensing.rng
    delay, history = sensing.delay, sensing.history
    mats, live, kinds, aux_values, icfg, fcfg = flight.kernel
    motors, rc_us, rc_lost, offboard = flight.motors, None, False, None
    next_t = flight.next_t
    for k in range(n_steps):
        t = k * dt
        if t + 1e-9 >= next_t:
            next_t = apply_events_until(flight, k, t)
            mats, live, kinds, aux_values, icfg, fcfg = flight.kernel
            motors, rc_us, rc_lost, offboard = (
                flight.motors, flight.rc_us, flight.rc_lost, flight.offboard
            )  # fmt: skip
        if flight.gusts:
            blow_gusts(flight, t)
        rc_now, off_now = k % rc_every == 0, k % off_every == 0
        if offboard is not None and hold.target_m is not None and off_now:
            offboard[1][2] = hold.throttle_for(x, dt * off_every, st[ph.ST_LANDED] == 0.0)
        qw, qx, qy, qz, p, q, r = x[6:13].tolist()
        roll, pitch, _ = euler_from_quaternion(qw, qx, qy, qz)
        if noisy:
            g = bias + (rng.normal(0.0, noise, 3) if noise else 0.0)
            p, q, r = p + float(g[0]), q + float(g[1]), r + float(g[2])
        est = (roll, pitch, p, q, r)
        if delay:
            history.append(est)
            est = history[max(0, len(history) - 1 - delay)]
        u_out, override = board.loop(
            BOOT_US + k * dt_us,
            est,
            rc_us if rc_now else None,
            rc_lost and rc_now,
            offboard if off_now else None,
        )
        u_in[0, :] = u_out
        armed = board.armed
        armed_log[k] = armed
        which = matrix_index(override)
        batt = float(st[ph.ST_BATT_V]) if sensed_batt is None else sensed_batt
        if motors is None:
            code = control(
                t, u_in, which, armed, mats, live, kinds, aux_values, icfg,
                fcfg, rho_mixer, batt, x, st, rotors, surfaces, par, jmat, jinv,
                health, substeps, dt_sub, trace, k, pulse_widths,
            )  # fmt: skip
        else:
            driven = motors.outputs(u_in[0], armed, batt, icfg, fcfg)
            code = cy.control_cycle_outputs_compiled(
                t, u_in, which, armed, mats, live, kinds, aux_values, icfg,
                fcfg, rho_mixer, batt, motors.channels, driven, x, st, rotors,
                surfaces, par, jmat, jinv, health, substeps, dt_sub, trace, k, pulse_widths,
            )  # fmt: skip
        if code:
            reason = _crash_reason(code, float(st[ph.ST_IMPACT]))
            return _Flown(trace, armed_log, k + 1, reason, t + dt)
    return _Flown(trace, armed_log, n_steps, None, None)


def _trace_arrays(flight: Flight, flown: _Flown, n_steps: int) -> dict[str, NDArray[Any]]:
    """The flown rows of the trace, by the names of :class:`SimResult`."""
    setpoint = np.full((n_steps, 3), np.nan)
    sp_changes = flight.sp_changes
    for i, (k0, sp) in enumerate(sp_changes):
        k1 = sp_changes[i + 1][0] if i + 1 < len(sp_changes) else n_steps
        setpoint[k0:k1] = sp
    rows = flown.rows
    tr = flown.trace[:rows]
    return {
        "t_s": tr[:, 0].copy(),
        "position_m": tr[:, 1:4].copy(),
        "velocity_m_s": tr[:, 4:7].copy(),
        "quaternion": tr[:, 7:11].copy(),
        "rates_rad_s": tr[:, 11:14].copy(),
        "euler_rad": tr[:, 14:17].copy(),
        "u": tr[:, 17:27].copy(),
        "raw": tr[:, 27:41].copy(),
        "omega_rad_s": tr[:, cy.TRACE_FIXED :].copy(),
        "setpoint": setpoint[:rows].copy(),
        "armed": flown.armed[:rows].copy(),
    }


def _final(x: NDArray[np.float64]) -> dict[str, list[float]]:
    """The final position, velocity, Euler angles and rates of the state ``x`` (lists)."""
    final_euler = euler_from_quaternion(*x[6:10].tolist())
    return {
        "position_m": [float(v) for v in x[0:3]],
        "velocity_m_s": [float(v) for v in x[3:6]],
        "euler_rad": [float(v) for v in final_euler],
        "rates_rad_s": [float(v) for v in x[10:13]],
    }


def _windy(
    wind_ned_m_s: tuple[float, float, float], events: tuple[Event, ...], t_end: float
) -> bool:
    """Whether any wind blew before ``t_end`` (s): the steady wind or a wind or gust event."""
    return any(wind_ned_m_s) or any(
        e.kind in ("wind", "gust") and any(float(v) for v in e.data["velocity_m_s"])
        for e in events
        if e.t_s < t_end
    )


def _result(
    flight: Flight,
    flown: _Flown,
    x: NDArray[np.float64],
    clock: _Clock,
    airframe: Airframe,
    wind_ned_m_s: tuple[float, float, float],
) -> SimResult:
    """The flight's result: the trace, its metrics and the verdict judged on them."""
    from flightmix.sim._metrics import flight_metrics

    scenario, values, events = flight.scenario, flight.values, flight.scenario.events
    result_arrays = _trace_arrays(flight, flown, clock.n_steps)
    t_end = float(flown.trace[flown.rows - 1, 0] + clock.dt)
    motor_outputs = tuple(int(o) for o in flight.vehicle.rotors[:, tb.R_OUT])
    floor = float(values.get("MOTOR_IDLE_THR", 0.1)) if values.get("ARM_SPIN_MOTORS", 1) else 0.0
    metrics = flight_metrics(
        result_arrays,
        motor_outputs=motor_outputs,
        idle=floor,
        steps=[e for e in events if e.kind == "step" and e.t_s < t_end],
        rate_hz=clock.rate_hz,
    )
    judged = judge(
        result_arrays,
        scenario,
        rate_hz=clock.rate_hz,
        crash_reason=flown.crash_reason,
        crash_t_s=flown.crash_t_s,
        refused=flight.refused if flight.wanted_arm else None,
        windy=_windy(wind_ned_m_s, events, t_end),
    )
    return SimResult(
        scenario=scenario.name,
        rate_hz=clock.rate_hz,
        motor_outputs=motor_outputs,
        motor_floor=max(floor, 0.0),
        rotor_labels=flight.vehicle.rotor_labels,
        verdict=judged.verdict,
        reason=judged.reason,
        crash_t_s=flown.crash_t_s,
        criteria=judged.criteria,
        airframe=airframe.name,
        checked=True,
        t_end_s=t_end,
        final=_final(x),
        metrics=metrics,
        events=tuple(flight.happened),
        warnings=tuple(dict.fromkeys(flight.warnings)),
        allocator=flight.allocator,
        **result_arrays,
    )


def simulate(
    params: ParamSet | Mapping[str, object] | Mixer | None,
    airframe: Airframe,
    scenario: Scenario,
    *,
    rate_hz: float = 500.0,
    substeps: int = DEFAULT_SUBSTEPS,
    sensors: SensorModel | None = None,
    vehicle: Vehicle | None = None,
    wind_ned_m_s: tuple[float, float, float] = (0.0, 0.0, 0.0),
    rc_rate_hz: float = 50.0,
    offboard_rate_hz: float = 100.0,
    allocator: str = FIRMWARE,
    pulse_widths: bool = True,
) -> SimResult:
    """Fly ``scenario`` with the firmware's controller and mixer on ``params`` and the physics
    of ``airframe``.

    Parameters
    ----------
    params
        The board's parameters (a :class:`~flightmix.ParamSet` or a mapping; missing ones take
        the firmware defaults), or the :class:`~flightmix.Mixer` already built from them (the
        run then uses it and builds none: the mixer is built once per run).
    airframe
        The vehicle; it must give ``inertia_kg_m2``.
    scenario
        What happens (:func:`flightmix.sim.builtin_scenario` or a YAML timeline).
    rate_hz
        IMU / control rate (Hz), 50..8000; the physics runs at ``rate_hz * substeps``.
    substeps
        RK4 steps per control cycle, 1..64.
    sensors
        Gyro noise, bias and delay (default: the truth).
    vehicle
        A physical vehicle to fly instead of the airframe's own (Monte-Carlo variants).
    wind_ned_m_s
        Steady wind at the start (NED, m/s); scenario ``wind`` events replace it.
    rc_rate_hz, offboard_rate_hz
        How often the receiver delivers an RC frame and the companion computer an offboard
        message (at most ``rate_hz``; each is delivered on the first cycle and then whenever
        its period has elapsed). The firmware muxes offboard commands only on RC frames.
    allocator
        Which strategy turns the controller's command into motor outputs: ``firmware`` (the
        board's own mix, default), ``px4``, ``ardupilot``, ``betaflight`` or ``optimal``, built
        from the intact vehicle of the mixer; after a motor failure only ``px4`` and
        ``optimal`` are told (:mod:`flightmix.sim._allocation`).
    pulse_widths
        True (default): each motor and servo is driven by the pulse width the board emits, in
        whole microseconds (the firmware truncates ``1000 + 1000 raw``), read back as the ESC
        reads it (``(pwm - 1000) / 1000``; a servo ``(pwm - 1500) / 500``), as in
        rosflight_sim; False: by the raw output before the truncation. The trace's ``raw`` is
        the mixer's output either way.

    The firmware's mixer and controller use the scenario's ``firmware_air_density`` (or the
    density at its ``field_altitude_m``) and ``firmware_battery_v`` when given, else the
    airframe's ``air_density`` and the simulated battery's terminal voltage.

    Returns
    -------
    SimResult

    Raises
    ------
    SimError
        Bad options, an unknown allocator or one the mixer cannot take (not a multirotor), or
        an airframe without inertia.
    """
    clock = _clock(rate_hz, substeps, rc_rate_hz, offboard_rate_hz, scenario.duration_s)
    check_allocator_name(allocator)
    sensing = _Sensing(sensors or SensorModel())
    flight, x, st = _prepared(params, airframe, scenario, vehicle, allocator, wind_ned_m_s)
    flown = _fly(flight, clock, x, st, sensing, pulse_widths)
    return _result(flight, flown, x, clock, airframe, wind_ned_m_s)


def _as_float_map_full(params: ParamSet) -> dict[str, float]:
    """Every parameter the board has (firmware defaults for the rest), as floats."""
    from flightmix.params import SCHEMA

    out = {name: float(spec.default) for name, spec in SCHEMA.items()}
    for name in params:
        if name in SCHEMA:
            out[name] = float(params.float_value(name))
    return out
