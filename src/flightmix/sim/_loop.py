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
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.design import GRAVITY, Airframe
from flightmix.errors import ScenarioError, SimError
from flightmix.firmware import Mixer, OutputType
from flightmix.firmware import _kernel as fk
from flightmix.model import Vehicle
from flightmix.params import ParamSet
from flightmix.sim import _physics as ph
from flightmix.sim._allocation import FIRMWARE, MotorAllocator, check_allocator_name
from flightmix.sim._attitude import euler_from_quaternion, quaternion_from_euler
from flightmix.sim._board import BoardController, board_controller
from flightmix.sim._scenario import InitialState, Scenario
from flightmix.sim._vehicle import battery_volts, kernel_params, sim_vehicle
from flightmix.sim._verdict import Criterion, judge

#: Board clock at the start of a scenario, microseconds.
BOOT_US = 2_000_000
#: Crash rules: ground impact faster than this (m/s) ...
CRASH_IMPACT_M_S = 2.0
#: ... or leaving a box of this half-width around the start (m).
CRASH_BOX_M = 1000.0
#: Default physics steps per control cycle (500 Hz control -> 1 kHz RK4).
DEFAULT_SUBSTEPS = 2


@dataclass(frozen=True)
class SensorModel:
    """What the controller sees instead of the truth: gyro white noise (rad/s, standard
    deviation per sample), a constant gyro bias (rad/s, body p, q, r), and a delay of whole
    control cycles on the whole estimate. Default: the truth."""

    gyro_noise_rad_s: float = 0.0
    gyro_bias_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    delay_cycles: int = 0
    seed: int = 0


@dataclass(frozen=True, eq=False)
class SimResult:
    """A simulated flight: one row per control cycle (the state the controller saw, the
    controller output ``u`` and the 14 raw mixer outputs it produced), the verdict, metrics.

    Attributes
    ----------
    t_s (N,), position_m (N, 3) NED, velocity_m_s (N, 3) NED, quaternion (N, 4) w x y z,
    euler_rad (N, 3) roll pitch yaw, rates_rad_s (N, 3) p q r, u (N, 10), raw (N, 14),
    omega_rad_s (N, n_rotors), setpoint (N, 3) roll (rad), pitch (rad), yaw rate (rad/s)
    commanded by offboard (NaN where not), armed (N,) bool
        The trace.
    verdict
        One of :data:`flightmix.sim._verdict.VERDICTS`: ``flew``, ``did-not-take-off``,
        ``lost-control``, ``crashed`` or ``not-applicable``.
    reason
        Why it did not fly, on one line (``None`` when it flew).
    crash_t_s
        When it crashed (``None`` otherwise).
    criteria
        Every criterion measured (:class:`flightmix.sim._verdict.Criterion`).
    airframe
        The airframe's name.
    checked
        False when it was flown without the preflight check (``flightmix sim --no-check``).
    t_end_s
        Time at the end of the simulation.
    final
        Final position, velocity, Euler angles and rates (lists).
    metrics
        See :func:`flightmix.sim._metrics.flight_metrics`.
    events
        ``(t_s, label)`` of the scenario's events that happened.
    warnings
        Remarks (the board refused to arm, the mixer drives an output the airframe does not
        have, hover physics only for a fixed wing, ...).
    allocator
        The allocation strategy that drove the motors (``firmware``: the board's own mix).
    """

    scenario: str
    rate_hz: float
    t_s: NDArray[np.float64]
    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    euler_rad: NDArray[np.float64]
    rates_rad_s: NDArray[np.float64]
    u: NDArray[np.float64]
    raw: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]
    setpoint: NDArray[np.float64]
    armed: NDArray[np.bool_]
    motor_outputs: tuple[int, ...]
    motor_floor: float
    rotor_labels: tuple[str, ...]
    verdict: str
    reason: str | None
    crash_t_s: float | None
    t_end_s: float
    final: Mapping[str, list[float]]
    metrics: Mapping[str, Any]
    events: tuple[tuple[float, str], ...]
    warnings: tuple[str, ...]
    allocator: str = FIRMWARE
    criteria: tuple[Criterion, ...] = ()
    airframe: str = ""
    checked: bool = True

    @property
    def flew(self) -> bool:
        """True when the verdict is ``flew``."""
        return self.verdict == "flew"

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix sim --json``)."""
        return {
            "scenario": self.scenario,
            "airframe": self.airframe,
            "verdict": self.verdict,
            "checked": self.checked,
            "allocator": self.allocator,
            "reason": self.reason,
            "criteria": [c.to_json() for c in self.criteria],
            "t_end_s": self.t_end_s,
            "crash_t_s": self.crash_t_s,
            "final": dict(self.final),
            "metrics": dict(self.metrics),
            "warnings": list(self.warnings),
        }


@dataclass
class _AltitudeHold:
    """Stands in for the companion computer: writes only the offboard throttle."""

    thrust_n: NDArray[np.float64]
    throttle: NDArray[np.float64]
    mass_kg: float
    target_m: float | None = None
    gravity_m_s2: float = GRAVITY
    integral: float = 0.0

    def throttle_for(self, x: NDArray[np.float64], dt: float, airborne: bool) -> float:
        if self.target_m is None:
            return 0.0
        h = -float(x[2])
        v_up = -float(x[5])
        err = self.target_m - h
        v_sp = min(max(1.2 * err, -1.0), 1.5)
        if airborne:
            self.integral = min(max(self.integral + 2.0 * (v_sp - v_up) * dt, -3.0), 3.0)
        acc = 3.0 * (v_sp - v_up) + self.integral
        g = self.gravity_m_s2
        acc = min(max(acc, -0.6 * g), 0.6 * g)
        tilt_cos = max(1.0 - 2.0 * (float(x[7]) ** 2 + float(x[8]) ** 2), 0.5)
        want = self.mass_kg * (g + acc) / tilt_cos
        thrust = self.thrust_list
        i = bisect.bisect_left(thrust, want)
        if i <= 0:
            return self.throttle_list[0]
        if i >= len(thrust):
            return self.throttle_list[-1]
        f = (want - thrust[i - 1]) / (thrust[i] - thrust[i - 1])
        return self.throttle_list[i - 1] + f * (self.throttle_list[i] - self.throttle_list[i - 1])

    def __post_init__(self) -> None:
        self.thrust_list = [float(v) for v in self.thrust_n]
        self.throttle_list = [float(v) for v in self.throttle]


def _crash_reason(code: int, impact_m_s: float) -> str:
    if code == ph.CRASH_IMPACT:
        return f"ground impact at {impact_m_s:.2f} m/s (above {CRASH_IMPACT_M_S:g})"
    if code == ph.CRASH_TILT:
        return "tilted past 90 degrees"
    if code == ph.CRASH_BOX:
        return f"left the {CRASH_BOX_M:g} m box around the start"
    return "the state is no longer finite"


def _param_values(params: ParamSet | Mapping[str, object] | None) -> ParamSet:
    if params is None:
        return ParamSet.empty()
    if isinstance(params, ParamSet):
        return params
    return ParamSet.from_mapping(params)


def _thrust_table(
    mixer: Mixer,
    board: BoardController,
    values: Mapping[str, float],
    vehicle: Vehicle,
    battery_v: float | None = None,
    rho: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vertical thrust (N) at level attitude for offboard throttle 0..1 (steady rotors), the
    mixer told ``battery_v`` (default the vehicle's) and ``rho`` (default the mixer's)."""
    volts = battery_volts(vehicle)
    sensed_v = volts if battery_v is None else battery_v
    scale = values.get("RC_MAX_THR", 0.7)
    if values.get("USE_MOTOR_PARAM", 0):
        scale *= board.max_thrust
    throttle = np.linspace(0.0, 1.0, 101)
    thrust = np.zeros_like(throttle)
    for i, thr in enumerate(throttle):
        wrench = [0.0, 0.0, -thr * scale, 0.0, 0.0, 0.0]
        if rho is None:
            out = mixer.mix(wrench, battery_voltage=sensed_v)
        else:
            out = mixer.mix(wrench, battery_voltage=sensed_v, rho=rho)
        total = 0.0
        for j in range(vehicle.n_rotors):
            c = float(min(max(out.raw[int(vehicle.rotors[j, ph.R_OUT])], 0.0), 1.0))
            w = ph.steady_omega(vehicle.rotors, j, c * volts)
            total += vehicle.rotors[j, ph.R_KT] * w * w * -vehicle.rotors[j, ph.R_AXIS + 2]
        thrust[i] = total
    if not np.all(np.isfinite(thrust)):
        thrust = np.nan_to_num(thrust)
    thrust = np.maximum.accumulate(thrust)
    keep = np.concatenate([[True], np.diff(thrust) > 0])
    return thrust[keep], throttle[keep]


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
    if not 50.0 <= rate_hz <= 8000.0:
        raise SimError(f"rate_hz: expected 50..8000 Hz, got {rate_hz!r}")
    for label, hz in (("rc_rate_hz", rc_rate_hz), ("offboard_rate_hz", offboard_rate_hz)):
        if not 1.0 <= hz <= rate_hz:
            raise SimError(f"{label}: expected 1 Hz up to rate_hz ({rate_hz:g}), got {hz!r}")
    rc_every = max(1, round(rate_hz / rc_rate_hz))
    off_every = max(1, round(rate_hz / offboard_rate_hz))
    if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 64:
        raise SimError(f"substeps: expected an integer 1..64, got {substeps!r}")
    check_allocator_name(allocator)
    sensors = sensors or SensorModel()
    mixer = params if isinstance(params, Mixer) else Mixer(_param_values(params))
    pset = mixer.params
    values = _as_float_map_full(pset)
    veh = vehicle if vehicle is not None else sim_vehicle(airframe)
    sensed_batt = scenario.firmware_battery_v
    sensed_rho: float | None = None
    if scenario.firmware_air_density is not None or scenario.field_altitude_m is not None:
        sensed_rho = scenario.sensed_air_density(airframe.air_density)
    board = board_controller(values, airframe.air_density if sensed_rho is None else sensed_rho)
    rho_mixer = veh.rho if sensed_rho is None else sensed_rho
    motors = None if allocator == FIRMWARE else MotorAllocator(allocator, mixer, rho_mixer)
    warnings = list(mixer.init_warnings) + _rotor_warnings(mixer, airframe.checked())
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
    dt = 1.0 / rate_hz
    dt_us = round(1e6 / rate_hz)
    n_steps = max(1, round(scenario.duration_s * rate_hz))
    n = veh.n_rotors
    x = np.zeros(13 + n + veh.n_surfaces)
    ini = scenario.initial
    if scenario.start == "trimmed-glide":
        ini = trimmed_glide(airframe)
    x[0:3] = ini.position_m
    x[3:6] = ini.velocity_m_s
    x[6:10] = quaternion_from_euler(*ini.euler_rad)
    x[10:13] = ini.rates_rad_s
    st = np.zeros(ph.N_STATUS)
    if x[2] >= 0.0:
        x[2] = 0.0
        st[ph.ST_LANDED] = 1.0
    st[ph.ST_BATT_V] = battery_volts(veh)
    par = kernel_params(veh, wind_ned_m_s)
    jmat = np.ascontiguousarray(veh.inertia_kg_m2)
    jinv = np.ascontiguousarray(np.linalg.inv(jmat))
    health = np.ones(max(n, 1))
    if scenario.start == "trimmed-glide":
        health[:] = 0.0  # the glide: every propeller stopped
    trace = np.zeros((n_steps, ph.TRACE_FIXED + n))
    setpoint = np.full((n_steps, 3), np.nan)
    armed_log = np.zeros(n_steps, dtype=np.bool_)
    mats, live, kinds, aux_values, icfg, fcfg = mixer.kernel_inputs()
    if motors is not None and motors.secondary_differs(mats):
        warnings.append(
            f"allocator {allocator}: the secondary mixer is not used (every command is "
            "allocated on the primary mixer's vehicle)"
        )
    u_in = np.zeros((1, 10))
    thrust_n, throttle = _thrust_table(mixer, board, values, veh, sensed_batt, sensed_rho)
    hold = _AltitudeHold(thrust_n, throttle, airframe.mass_kg, gravity_m_s2=veh.gravity_m_s2)
    rng = np.random.default_rng(sensors.seed)
    bias = np.asarray(sensors.gyro_bias_rad_s, dtype=np.float64)
    history: list[tuple[float, float, float, float, float]] = []

    events = scenario.events
    ptr = 0
    next_t = events[0].t_s if events else math.inf
    par[ph.P_ALLOW_TILT] = 1.0 if scenario.allow_tilt else 0.0
    par[ph.P_BOX : ph.P_BOX + 3] = ini.position_m
    par[ph.P_BOX_HALF] = CRASH_BOX_M
    par[ph.P_IMPACT] = CRASH_IMPACT_M_S
    rc_us: tuple[int, ...] | None = None
    rc_lost = False
    offboard: tuple[int, list[float], list[bool]] | None = None
    base_wind = [float(v) for v in wind_ned_m_s]
    gusts: list[tuple[float, float, list[float]]] = []
    happened: list[tuple[float, str]] = []
    sp_changes: list[tuple[int, tuple[float, float, float]]] = []
    verdict, reason, crash_t = "flew", None, None
    wanted_arm = False
    refused: str | None = None
    rows = n_steps
    noisy = sensors.gyro_noise_rad_s > 0.0 or bool(bias.any())
    delay = sensors.delay_cycles
    control = ph.control_cycle_compiled
    rotors, surfaces = veh.rotors, veh.surfaces
    dt_sub = dt / substeps
    which_of: dict[int, int] = {}
    for k in range(n_steps):
        t = k * dt
        if t + 1e-9 >= next_t:
            while ptr < len(events) and events[ptr].t_s <= t + 1e-9:
                e = events[ptr]
                ptr += 1
                happened.append((e.t_s, e.describe()))
                kind, data = e.kind, e.data
                if kind == "arm":
                    wanted_arm = True
                    why = board.arm() if not mixer.init_errors else "; ".join(mixer.init_errors)
                    if why is not None:
                        if board.errors & 0x80:
                            why += (
                                f" (FAILSAFE_THR = {values.get('FAILSAFE_THR', -1.0):g} is "
                                "outside 0..1: set it, e.g. --set FAILSAFE_THR=0.3)"
                            )
                        refused = why if why.startswith("refusing") else f"refusing to arm: {why}"
                        warnings.append(f"t = {t:.3f} s: {refused}")
                elif kind == "disarm":
                    board.disarm()
                elif kind == "rc":
                    rc_lost = bool(data.get("lost", False))
                    if not rc_lost:
                        rc_us = tuple(int(v) for v in data["us"])
                elif kind == "offboard":
                    if data.get("stop"):
                        offboard = None
                        sp_changes.append((k, (math.nan, math.nan, math.nan)))
                    else:
                        u = [float(v) for v in data["u"]]
                        if hold.target_m is not None and offboard is not None:
                            u[2] = offboard[1][2]
                        mode = int(data["mode"])
                        offboard = (mode, u, [bool(v) for v in data["valid"]])
                        if mode == 2:
                            sp_changes.append((k, (u[3], u[4], u[5])))
                        elif mode == 1:
                            sp_changes.append((k, (math.nan, math.nan, u[5])))
                        else:
                            sp_changes.append((k, (math.nan, math.nan, math.nan)))
                elif kind == "set":
                    changes = {str(name): float(v) for name, v in data.items()}
                    pset = pset.updated(changes)
                    values.update(changes)
                    board.set_params(changes)
                    mixer = Mixer(pset)
                    mats, live, kinds, aux_values, icfg, fcfg = mixer.kernel_inputs()
                    if motors is not None:  # the new mixer's vehicle, told of stopped motors
                        motors = MotorAllocator(allocator, mixer, rho_mixer)
                        for i in range(n):
                            if health[i] == 0.0:
                                motors.set_thrust(int(rotors[i, ph.R_OUT]), 0.0)
                elif kind == "motor":
                    out = int(data["output"])
                    hit = [i for i in range(n) if int(rotors[i, ph.R_OUT]) == out]
                    if not hit:
                        raise ScenarioError(f"motor fault at {e.t_s:g} s: no rotor on output {out}")
                    for i in hit:
                        health[i] = float(data["thrust"])
                    if motors is not None:
                        motors.set_thrust(out, float(data["thrust"]))
                elif kind == "battery":
                    par[ph.P_BATT_V] = float(data["voltage_v"])
                elif kind == "wind":
                    base_wind = [float(v) for v in data["velocity_m_s"]]
                    par[ph.P_WIND : ph.P_WIND + 3] = base_wind
                elif kind == "gust":
                    peak = [float(v) for v in data["velocity_m_s"]]
                    gusts.append((e.t_s, float(data["duration_s"]), peak))
                elif kind == "altitude":
                    target = data.get("altitude_m")
                    hold.target_m = None if target is None else float(target)
            next_t = events[ptr].t_s if ptr < len(events) else math.inf
        if gusts:
            wind = list(base_wind)
            for t0, dur, peak in gusts:
                if t0 <= t <= t0 + dur:
                    f = 0.5 * (1.0 - math.cos(2.0 * math.pi * (t - t0) / dur))
                    for j in range(3):
                        wind[j] += f * peak[j]
            par[ph.P_WIND : ph.P_WIND + 3] = wind
            gusts = [g for g in gusts if t <= g[0] + g[1]]
        if offboard is not None and hold.target_m is not None and k % off_every == 0:
            offboard[1][2] = hold.throttle_for(x, dt * off_every, st[ph.ST_LANDED] == 0.0)
        qw, qx, qy, qz, p, q, r = x[6:13].tolist()
        roll, pitch, _ = euler_from_quaternion(qw, qx, qy, qz)
        if noisy:
            g = bias + (
                rng.normal(0.0, sensors.gyro_noise_rad_s, 3) if sensors.gyro_noise_rad_s else 0.0
            )
            p, q, r = p + float(g[0]), q + float(g[1]), r + float(g[2])
        est = (roll, pitch, p, q, r)
        if delay:
            history.append(est)
            est = history[max(0, len(history) - 1 - delay)]
        u_out, override = board.loop(
            BOOT_US + k * dt_us,
            est,
            rc_us if k % rc_every == 0 else None,
            rc_lost and k % rc_every == 0,
            offboard if k % off_every == 0 else None,
        )
        u_in[0, :] = u_out
        armed = board.armed
        armed_log[k] = armed
        which = which_of[override] if override in which_of else fk.matrix_index(override)
        batt = float(st[ph.ST_BATT_V]) if sensed_batt is None else sensed_batt
        if motors is None:
            code = control(
                t, u_in, which, armed, mats, live, kinds, aux_values, icfg,
                fcfg, rho_mixer, batt, x, st, rotors, surfaces, par, jmat, jinv,
                health, substeps, dt_sub, trace, k, pulse_widths,
            )  # fmt: skip
        else:
            driven = motors.outputs(u_in[0], armed, batt, icfg, fcfg)
            code = ph.control_cycle_outputs_compiled(
                t, u_in, which, armed, mats, live, kinds, aux_values, icfg,
                fcfg, rho_mixer, batt, motors.channels, driven, x, st, rotors,
                surfaces, par, jmat, jinv, health, substeps, dt_sub, trace, k, pulse_widths,
            )  # fmt: skip
        if code:
            verdict, crash_t = "crashed", t + dt
            reason = _crash_reason(code, float(st[ph.ST_IMPACT]))
            rows = k + 1
            break
    for i, (k0, sp) in enumerate(sp_changes):
        k1 = sp_changes[i + 1][0] if i + 1 < len(sp_changes) else n_steps
        setpoint[k0:k1] = sp
    from flightmix.sim._metrics import flight_metrics


    tr = trace[:rows]
    t_end = float(tr[-1, 0] + dt)
    result_arrays = {
        "t_s": tr[:, 0].copy(),
        "position_m": tr[:, 1:4].copy(),
        "velocity_m_s": tr[:, 4:7].copy(),
        "quaternion": tr[:, 7:11].copy(),
        "rates_rad_s": tr[:, 11:14].copy(),
        "euler_rad": tr[:, 14:17].copy(),
        "u": tr[:, 17:27].copy(),
        "raw": tr[:, 27:41].copy(),
        "omega_rad_s": tr[:, ph.TRACE_FIXED :].copy(),
        "setpoint": setpoint[:rows].copy(),
        "armed": armed_log[:rows].copy(),
    }
    final_euler = euler_from_quaternion(*x[6:10].tolist())
    final = {
        "position_m": [float(v) for v in x[0:3]],
        "velocity_m_s": [float(v) for v in x[3:6]],
        "euler_rad": [float(v) for v in final_euler],
        "rates_rad_s": [float(v) for v in x[10:13]],
    }
    motor_outputs = tuple(int(o) for o in veh.rotors[:, ph.R_OUT])
    floor = float(values.get("MOTOR_IDLE_THR", 0.1)) if values.get("ARM_SPIN_MOTORS", 1) else 0.0
    metrics = flight_metrics(
        result_arrays,
        motor_outputs=motor_outputs,
        idle=floor,
        steps=[e for e in events if e.kind == "step" and e.t_s < t_end],
        rate_hz=rate_hz,
    )
    windy = any(wind_ned_m_s) or any(
        e.kind in ("wind", "gust") and any(float(v) for v in e.data["velocity_m_s"])
        for e in events
        if e.t_s < t_end
    )
    judged = judge(
        result_arrays,
        scenario,
        rate_hz=rate_hz,
        crash_reason=reason if verdict == "crashed" else None,
        crash_t_s=crash_t,
        refused=refused if wanted_arm else None,
        windy=windy,
    )
    return SimResult(
        scenario=scenario.name,
        rate_hz=rate_hz,
        motor_outputs=motor_outputs,
        motor_floor=max(floor, 0.0),
        rotor_labels=veh.rotor_labels,
        verdict=judged.verdict,
        reason=judged.reason,
        crash_t_s=crash_t,
        criteria=judged.criteria,
        airframe=airframe.name,
        checked=True,
        t_end_s=t_end,
        final=final,
        metrics=metrics,
        events=tuple(happened),
        warnings=tuple(dict.fromkeys(warnings)),
        allocator=allocator,
        **result_arrays,
    )


def trimmed_glide(airframe: Airframe, altitude_m: float = 200.0) -> InitialState:
    """The airframe's trimmed glide, wings level, ``altitude_m`` up: the angle of attack where
    the pitching moment is zero (``-cm_0 / cm_alpha``), the speed at which lift and drag
    balance the weight, the descent angle ``atan(C_D / C_L)``, elevator neutral.

    An airframe without an aero block flies in hover physics only (its surfaces give their
    ``torque_per_unit`` at every airspeed): it is released at rest ``altitude_m`` up, which is
    enough to see each surface answer with the right sign.

    Raises
    ------
    ScenarioError
        The airframe has no trimmed glide (no positive lift at the trim angle of attack).
    """
    w = airframe.aero
    if w is None:
        return InitialState(position_m=(0.0, 0.0, -altitude_m))
    alpha = -w.cm_0 / w.cm_alpha if w.cm_alpha else 0.0
    cl = w.cl_0 + w.cl_alpha * alpha
    aspect = w.wing_span_m**2 / w.wing_area_m2
    cd = w.cd_p + cl**2 / (math.pi * w.oswald_efficiency * aspect)
    if not cl > 0.0:
        raise ScenarioError(
            f"{airframe.name}: no trimmed glide (lift coefficient {cl:.3g} at the trim angle of "
            f"attack {math.degrees(alpha):.3g} deg)"
        )
    rho = airframe.air_density
    lift_and_drag = rho * w.wing_area_m2 * math.hypot(cl, cd)
    speed = math.sqrt(2.0 * airframe.mass_kg * airframe.gravity_m_s2 / lift_and_drag)
    gamma = math.atan2(cd, cl)
    return InitialState(
        position_m=(0.0, 0.0, -altitude_m),
        velocity_m_s=(speed * math.cos(gamma), 0.0, speed * math.sin(gamma)),
        euler_rad=(0.0, alpha - gamma, 0.0),
    )


def _as_float_map_full(params: ParamSet) -> dict[str, float]:
    """Every parameter the board has (firmware defaults for the rest), as floats."""
    from flightmix.params import SCHEMA

    out = {name: float(spec.default) for name, spec in SCHEMA.items()}
    for name in params:
        if name in SCHEMA:
            out[name] = float(params.float_value(name))
    return out
