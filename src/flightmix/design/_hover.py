"""Hover and thrust: what a designed mixer does at the vehicle's weight, and what follows.

:func:`hover_of` flies the hover command through flightmix's firmware-equivalent mixer
(:class:`~flightmix.firmware.Mixer`) and each rotor's own motor model
(:func:`wrench_of_outputs`) into a :class:`HoverReport`; :func:`max_thrust` is the
:class:`ThrustReport` at full battery voltage. From the hover follow the settings and remarks of
the design: FAILSAFE_THR (:func:`failsafe_throttle`), the idling pushers that ARM_SPIN_MOTORS
would spin (:func:`idle_pushers`), the torque per unit command the gains need
(:func:`torque_per_unit`) and the warning when the vehicle cannot hover
(:func:`cannot_hover_warning`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.design import _maths as maths
from flightmix.design._maths import Controllability
from flightmix.firmware import Mixer
from flightmix.model import GRAVITY, Airframe, effectiveness
from flightmix.params import SCHEMA, ParamSet

__all__ = [
    "FAILSAFE_OF_HOVER",
    "HoverReport",
    "ThrustReport",
    "balance_text",
    "cannot_hover_warning",
    "failsafe_throttle",
    "hover_of",
    "idle_pushers",
    "max_thrust",
    "torque_per_unit",
    "wrench_of_outputs",
]

#: FAILSAFE_THR as a fraction of the hover stick throttle (:func:`failsafe_throttle`).
FAILSAFE_OF_HOVER = 0.9


@dataclass(frozen=True)
class HoverReport:
    """Hover at the vehicle mass, through flightmix's firmware-equivalent mixer.

    Attributes
    ----------
    command
        The mixer command ``u`` (6,): ``[0, 0, -m g, 0, 0, 0]`` in N (physical), or ``-m g``
        over the Fz unit (normalised).
    raw, pwm_us
        The board's raw output (throttle for motors, servo position in [0, 1]) and pulse width of
        each actuator, rotors first.
    omega_rad_s, thrust_n
        Speed and thrust of each rotor from the motor model at that throttle (the rotor's own
        motor and propeller), at full battery voltage.
    wrench
        The resulting wrench (6,), N and N m.
    weight_n
        ``m g``.
    thrust_error
        ``|force + weight| / weight`` (relative): 0 when the thrust holds the vehicle exactly.
    saturated
        The firmware scaled the motors down (an output above 1).
    at_idle
        Rotors the hover needs below the idle throttle (or negative), which the firmware raises
        to idle: the hover is then not what was asked.
    idling
        Rotors the hover does not use (e.g. a quadplane's pusher): they turn at idle
        (ARM_SPIN_MOTORS) and their share of attitude commands around hover is lost.
    """

    command: tuple[float, ...]
    raw: tuple[float, ...]
    pwm_us: tuple[int, ...]
    omega_rad_s: tuple[float, ...]
    thrust_n: tuple[float, ...]
    wrench: tuple[float, ...]
    weight_n: float
    thrust_error: float
    saturated: bool
    at_idle: tuple[str, ...]
    idling: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        """Every motor within (idle, 1) and no saturation scaling."""
        return not self.saturated and not self.at_idle


def balance_text(wrench: Sequence[float], weight_n: float) -> str:
    """The hover's force balance as the error figure is computed: ``|F + W| / |W|`` over all
    three force axes, so a horizontal force (an idling pusher's) is named beside the vertical
    balance rather than hidden in it.

    >>> balance_text([0.0, 0.0, -10.0, 0.0, 0.0, 0.0], 10.0)
    'thrust up 10 N for a weight of 10 N (force error 0 % of the weight)'
    >>> balance_text([0.5, 0.0, -10.0, 0.0, 0.0, 0.0], 10.0).split("), ")[1]
    'horizontal force 0.5 N (Fx 0.5 N, Fy 0 N): force error 5 % of the weight'
    """
    fx, fy, fz = (float(x) for x in wrench[:3])
    up = -fz
    vertical = abs(up - weight_n) / weight_n
    horizontal = math.hypot(fx, fy)
    total = math.sqrt(fx * fx + fy * fy + (up - weight_n) ** 2) / weight_n
    head = f"thrust up {up:.5g} N for a weight of {weight_n:.5g} N"
    if horizontal <= 1e-6 * weight_n:
        return f"{head} (force error {100 * total:.3g} % of the weight)"
    return (
        f"{head} (vertical error {100 * vertical:.3g} %), horizontal force {horizontal:.4g} N "
        f"(Fx {fx:.4g} N, Fy {fy:.4g} N): force error {100 * total:.3g} % of the weight"
    )


@dataclass(frozen=True)
class ThrustReport:
    """Maximum thrust at full battery voltage: per rotor (N), total, upward total,
    thrust-to-weight (upward over ``m g``) and the firmware's throttle scale
    ``NUM_MOTORS * T_max`` (section 5; what full RC throttle means with ``USE_MOTOR_PARAM = 1``
    before ``RC_MAX_THR``)."""

    per_rotor_n: tuple[float, ...]
    total_n: float
    upward_n: float
    thrust_to_weight: float
    firmware_throttle_scale_n: float


def cannot_hover_warning(af: Airframe, hover: HoverReport | None) -> str | None:
    """``mass_kg: cannot hover at M kg (why)`` when the hover is not feasible, else None."""
    if hover is None or hover.feasible:
        return None
    why = (
        "motors saturate"
        if hover.saturated
        else f"{', '.join(hover.at_idle)} would need less than the idle throttle"
    )
    return f"{af.where('mass_kg')}: cannot hover at {af.mass_kg:g} kg ({why})"


def idle_pushers(af: Airframe, hover: HoverReport | None) -> list[str]:
    """The labels of rotors the hover leaves unused whose thrust is not upward (a quadplane's
    pusher): with ARM_SPIN_MOTORS they idle and push the hovering vehicle."""
    if hover is None or not hover.idling:
        return []
    labels = af.actuator_labels()
    return [
        labels[i]
        for i, r in enumerate(af.rotors)
        if labels[i] in hover.idling and -r.axis[2] <= 0.5
    ]


def failsafe_throttle(
    hover: HoverReport | None, thrust: ThrustReport | None, normalised: bool, params: ParamSet
) -> float | None:
    """FAILSAFE_THR a little below hover: :data:`FAILSAFE_OF_HOVER` of the RC throttle stick
    that holds the weight (on RC loss the board commands FAILSAFE_THR x RC_MAX_THR, times
    NUM_MOTORS x T_max newtons for a mixer in N), rounded down to 0.01, so the vehicle sinks
    slowly instead of dropping (a fixed 0.3 lifted 16 % of the octo's weight, and 113 % of the
    quad's in N); ``None`` (keep the default) without a feasible hover."""
    if hover is None or not hover.feasible:
        return None
    scale = params.float_value("RC_MAX_THR")
    if not normalised:
        if thrust is None or not thrust.firmware_throttle_scale_n > 0.0:
            return None
        scale *= thrust.firmware_throttle_scale_n
    stick = abs(hover.command[2]) / scale if scale > 0.0 else 0.0
    if not 0.0 < stick <= 1.0:
        return None
    return math.floor(100.0 * FAILSAFE_OF_HOVER * stick) / 100.0


def wrench_of_outputs(
    af: Airframe, b: NDArray[np.float64], raw: Sequence[float], battery_v: float
) -> tuple[NDArray[np.float64], list[float], list[float]]:
    """Wrench (6,) from the board's raw outputs (actuator order), with each rotor's speed
    (rad/s) and thrust (N) from its own motor model; ``b`` is the effectiveness matrix."""
    rho = af.air_density
    command = np.zeros(af.n_actuators)
    omegas: list[float] = []
    thrusts: list[float] = []
    for i in range(len(af.rotors)):
        prop, motor = af.rotor_propeller(i), af.rotor_motor(i)
        omega = maths.omega_for_voltage(prop, motor, rho, float(raw[i]) * battery_v)
        omegas.append(omega)
        thrusts.append(prop.thrust_gain(rho) * omega * omega)
        command[i] = omega * omega
    for j in range(len(af.surfaces)):
        k = len(af.rotors) + j
        command[k] = (float(raw[k]) - 0.5) * 2.0
    return b @ command, omegas, thrusts


def hover_of(
    af: Airframe,
    ctrl: Controllability,
    mixer: NDArray[np.float64],
    units: NDArray[np.float64],
    params: ParamSet,
    normalised: bool,
) -> tuple[HoverReport | None, str | None]:
    """Hover through the firmware-equivalent mixer, and a remark about it.

    Physical form: ``u = [0, 0, -m g, 0, 0, 0]`` in newtons, which the motor model turns into
    exactly that thrust. Normalised form: the canned convention takes thrust proportional to
    throttle, which the motors do not follow, so the Fz command that holds the weight through
    the motor model is searched for (bisection on [-1, 0]).
    """
    if "Fz" not in ctrl.controlled:
        return None, "not possible: the airframe has no vertical thrust (Fz not controlled)"
    weight = af.mass_kg * GRAVITY
    board = Mixer(params)
    outputs = af.outputs()
    b = effectiveness(af)

    def mix(fz: float) -> tuple[Any, list[float], NDArray[np.float64]]:
        out = board.mix(
            [0.0, 0.0, fz, 0.0, 0.0, 0.0], battery_voltage=af.battery_max_v, rho=af.air_density
        )
        raw = [float(out.raw[o]) for o in outputs]
        return out, raw, wrench_of_outputs(af, b, raw, af.battery_max_v)[0]

    note = None
    short = False
    if normalised:
        lo, hi = -1.0, 0.0  # lo: more thrust
        if -mix(lo)[2][2] < weight:
            fz, short = lo, True
        else:
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                if -mix(mid)[2][2] >= weight:
                    lo = mid
                else:
                    hi = mid
            fz = 0.5 * (lo + hi)
        linear = -weight / units[2]
        note = (
            f"normalised form: the Fz command that holds the weight through the motor model is "
            f"{fz:.4g}; the canned convention (thrust proportional to throttle) would say "
            f"{linear:.4g}"
        )
    else:
        fz = -weight
    out, raw, wrench = mix(fz)
    _, omegas, thrusts = wrench_of_outputs(af, b, raw, af.battery_max_v)
    need = np.array([0.0, 0.0, -weight])
    err = float(np.linalg.norm(wrench[:3] - need) / weight)
    idle = float(SCHEMA["MOTOR_IDLE_THR"].default)
    labels = af.actuator_labels()
    u = [0.0, 0.0, fz, 0.0, 0.0, 0.0]
    x0 = mixer @ np.array(u)
    n_r = len(af.rotors)
    idle_cmd = maths.idle_output(af, normalised, idle)
    top = float(np.abs(x0[:n_r]).max()) if n_r else 0.0
    unused = [abs(float(x)) <= 1e-9 * top for x in x0[:n_r]]
    at_idle = tuple(labels[i] for i in range(n_r) if not unused[i] and float(x0[i]) < idle_cmd)
    idling = tuple(labels[i] for i in range(n_r) if unused[i])
    hover = HoverReport(
        command=tuple(u),
        raw=tuple(raw[:n_r]),
        pwm_us=tuple(int(out.pwm_us[o]) for o in outputs[:n_r]),
        omega_rad_s=tuple(omegas),
        thrust_n=tuple(thrusts),
        wrench=tuple(float(x) for x in wrench),
        weight_n=weight,
        thrust_error=err,
        saturated=short or out.max_output > 1.0,
        at_idle=at_idle,
        idling=idling,
    )
    return hover, note


def torque_per_unit(af: Airframe, params: ParamSet, fz: float) -> tuple[float, float, float]:
    """N m about each torque axis per unit of torque command at hover (thrust command ``fz``),
    through the firmware-equivalent mixer and the motor model (central difference over 0.01
    of a unit); 1 for a physical mixer (its torque inputs are N m)."""
    if int(params.value("USE_MOTOR_PARAM")) != 0:
        return (1.0, 1.0, 1.0)
    board = Mixer(params)
    outputs = af.outputs()
    b = effectiveness(af)
    out: list[float] = []
    h = 0.01
    for k in range(3):
        torque = []
        for sign in (1.0, -1.0):
            u = [0.0, 0.0, fz, 0.0, 0.0, 0.0]
            u[3 + k] = sign * h
            mixed = board.mix(u, battery_voltage=af.battery_max_v, rho=af.air_density)
            raw = [float(mixed.raw[o]) for o in outputs]
            torque.append(float(wrench_of_outputs(af, b, raw, af.battery_max_v)[0][3 + k]))
        out.append((torque[0] - torque[1]) / (2.0 * h))
    return out[0], out[1], out[2]


def max_thrust(af: Airframe) -> ThrustReport:
    """Maximum thrust of ``af``'s rotors at full battery voltage, each with its own motor and
    propeller, and the firmware's throttle scale from the shared ones."""
    rho, volts = af.air_density, af.battery_max_v
    per = []
    up = 0.0
    for i, r in enumerate(af.rotors):
        p, m = af.rotor_propeller(i), af.rotor_motor(i)
        t = p.thrust_gain(rho) * maths.omega_for_voltage(p, m, rho, volts) ** 2
        per.append(t)
        up += t * max(0.0, -r.axis[2])
    # Section 5: the firmware's T_max from the shared parameters, times NUM_MOTORS.
    omega = maths.omega_for_voltage(af.propeller, af.motor, rho, volts)
    scale = af.propeller.thrust_gain(rho) * omega * omega * len(af.rotors)
    return ThrustReport(
        per_rotor_n=tuple(per),
        total_n=float(sum(per)),
        upward_n=up,
        thrust_to_weight=up / (af.mass_kg * GRAVITY),
        firmware_throttle_scale_n=scale,
    )
