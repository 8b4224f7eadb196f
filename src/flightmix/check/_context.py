"""What the rules look at: the parameter set as the board holds it, and figures derived from it.

:class:`Context` is built once per check. It holds the firmware-equivalent
:class:`~flightmix.Mixer`, the header in force, the applied matrices, what kind of vehicle the
mixer is for, the RC throttle input, the motor model's maximum thrust and the hover point.

Hover. The hover point is the RC throttle command ``u[RC_F_AXIS]`` (negated on Fz: NED, up is
-z) with every other input 0, mixed by the firmware-equivalent mixer with the primary's rows at
BATT_VOLT_MAX and ``MOTOR_IDLE_THR = 0`` (so that the idle floor does not hide the outputs):

- with an airframe file (it has a mass ``m``) and ``USE_MOTOR_PARAM = 1``: ``-m g`` newtons;
- with an airframe file and a normalised mixer: the throttle at which the airframe's motors and
  propellers, driven with the mixer's outputs at the airframe's full battery voltage, lift
  ``m g`` (found by sweeping the throttle 0..1);
- otherwise (no mass known) half throttle: ``-0.5``, or ``-0.5 T_max`` newtons with
  ``USE_MOTOR_PARAM = 1`` (``T_max`` of reference section 5), a reference point for the rules
  that need one (yaw balance, the output-above-2 warning, idle throttle) but not a claim about
  the vehicle's weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.check._airframes import ExpectedAirframe
from flightmix.firmware import (
    CANNED_NAMES,
    CUSTOM_MIXER_ID,
    FIXED_WING_IDS,
    Board,
    Mixer,
    OutputType,
)
from flightmix.model import (
    AXIS_LABELS,
    DEFAULT_AIR_DENSITY,
    GRAVITY,
    INPUT_LABELS,
    Airframe,
    RotorModel,
)
from flightmix.params import FLOAT32_MAX, N_MIXER_OUTPUTS, ParamSet

#: The throttle (0..1) taken as hover when no mass is known.
NOMINAL_HOVER_THROTTLE = 0.5

AXIS_NAMES = AXIS_LABELS
VehicleKind = Literal["multirotor", "fixed_wing", "esc_calibration", "other"]


@dataclass(frozen=True, eq=False)
class Hover:
    """The hover point.

    Attributes
    ----------
    u
        The command (10,): ``u[axis]`` the throttle, everything else 0.
    level
        What ``u[axis]`` stands for: throttle 0..1 or newtons.
    basis
        ``"mass"`` (from the airframe's mass) or ``"nominal"`` (half throttle).
    dot
        The primary's dot products per output (10,), before the motor model.
    outputs
        The raw outputs per mixer output (10,), after the firmware's saturation scaling and
        clamping, with no idle floor.
    max_output
        The firmware's saturation divisor (largest |motor output| before scaling, at least 1).
    reachable
        False when the motors cannot produce the hover thrust (mass known).
    """

    u: NDArray[np.float64]
    level: float
    basis: Literal["mass", "nominal"]
    dot: NDArray[np.float64]
    outputs: NDArray[np.float64]
    max_output: float
    reachable: bool = True

    def describe(self, physical: bool) -> str:
        """``hover (half throttle)`` or ``hover (2.5 kg: 24.5 N)`` for messages."""
        if self.basis == "nominal":
            if physical:
                return f"half throttle ({self.level:.4g} N)"
            return "half throttle"
        if physical:
            return f"hover ({self.level:.4g} N)"
        return f"hover (throttle {self.level:.3g})"


@dataclass(frozen=True, eq=False)
class Context:
    """Everything the rules read. Build with :func:`build_context`."""

    params: ParamSet
    present: frozenset[str]
    board: Board
    airframe: ExpectedAirframe | None
    mixer: Mixer | None
    primary_id: int
    secondary_id: int
    use_motor_param: bool
    fixed_wing_flag: bool
    types: tuple[OutputType, ...]
    rates: tuple[float, ...]
    primary: NDArray[np.float64]
    secondary: NDArray[np.float64] | None
    kind: VehicleKind
    expected_fixed_wing: bool | None
    throttle_axis: int
    throttle_sign: float
    t_max: float | None
    hover: Hover | None
    #: The same mixer with MOTOR_IDLE_THR = 0, to see outputs without the idle floor.
    probe: Mixer | None = None
    #: Names the file gives whose entries the board would skip (wrong type, bad value).
    skipped: frozenset[str] = frozenset()

    # -- convenience ---------------------------------------------------------------------------
    @property
    def lines(self) -> dict[str, int]:
        """name -> line in the file."""
        return dict(self.params.lines)

    @property
    def primary_is_custom(self) -> bool:
        """PRIMARY_MIXER is 11."""
        return self.primary_id == CUSTOM_MIXER_ID

    @property
    def secondary_valid(self) -> bool:
        """SECONDARY_MIXER is 0..11 (else the secondary is the primary's copy)."""
        return 0 <= self.secondary_id <= CUSTOM_MIXER_ID

    @property
    def physical(self) -> bool:
        """The primary is custom with USE_MOTOR_PARAM = 1: inputs are newtons, outputs Omega^2."""
        return self.primary_is_custom and self.use_motor_param

    @property
    def multirotor(self) -> bool:
        """The board runs the multirotor path for a multirotor mixer."""
        return not self.fixed_wing_flag and self.kind == "multirotor"

    def outputs_of(self, *kinds: OutputType) -> list[int]:
        """The board's outputs whose header type is one of ``kinds``."""
        return [
            i for i in range(min(N_MIXER_OUTPUTS, self.board.n_outputs)) if self.types[i] in kinds
        ]

    @property
    def motors(self) -> list[int]:
        """The board's motor outputs."""
        return self.outputs_of(OutputType.MOTOR)

    @property
    def servos(self) -> list[int]:
        """The board's servo outputs."""
        return self.outputs_of(OutputType.SERVO)

    def mixer_label(self, mixer_id: int) -> str:
        """``2 (quad_x)``, ``11 (custom)``."""
        if 0 <= mixer_id < len(CANNED_NAMES):
            return f"{mixer_id} ({CANNED_NAMES[mixer_id]})"
        return f"{mixer_id} (custom)" if mixer_id == CUSTOM_MIXER_ID else str(mixer_id)

    def value(self, name: str) -> float:
        """The numeric value of board parameter ``name`` (file or default)."""
        return float(self.params.value(name))


def input_label(row: int) -> str:
    """``Qx (roll)`` for rows 0..5, ``u6`` ... for the pass-through inputs."""
    return AXIS_NAMES[row] if row < 6 else INPUT_LABELS[row]


def vehicle_kind(
    primary_id: int,
    types: tuple[OutputType, ...],
    airframe: ExpectedAirframe | None,
) -> tuple[VehicleKind, bool | None]:
    """What the primary mixer is for, and whether it needs FIXED_WING = 1 (None: cannot tell)."""
    if primary_id == 0:
        return "esc_calibration", False
    if primary_id in FIXED_WING_IDS:
        return "fixed_wing", True
    if 0 < primary_id < CUSTOM_MIXER_ID:
        return "multirotor", False
    if airframe is not None:
        rotors = sum(a.kind == "motor" for a in airframe.actuators)
        surfaces = sum(a.kind == "servo" for a in airframe.actuators)
    else:
        rotors = sum(t == OutputType.MOTOR for t in types)
        surfaces = sum(t == OutputType.SERVO for t in types)
    if surfaces == 0 and rotors >= 3:
        return "multirotor", False
    if surfaces >= 1 and rotors <= 2:
        return "fixed_wing", True
    if rotors >= 3:
        return "multirotor", None  # a hybrid (VTOL): hovers on its rotors
    return "other", None


def max_thrust(params: ParamSet) -> float | None:
    """The firmware's maximum thrust T_max in newtons (reference section 5), or None when the
    motor parameters give none (zero or negative constants, or a thrust beyond float32)."""
    model = RotorModel.from_params(params, DEFAULT_AIR_DENSITY)
    n = int(params.value("NUM_MOTORS"))
    if not model.physical or model.ct <= 0:
        return None
    thrust = model.max_thrust(float(params.value("BATT_VOLT_MAX"))) * n
    # A thrust the firmware's float32 cannot hold (e.g. BATT_VOLT_MAX = 3e38) is no thrust: the
    # hover command would overflow; ``motor_constants`` reports the cause.
    return thrust if math.isfinite(thrust) and abs(thrust) <= FLOAT32_MAX else None


def motor_speed(model: RotorModel, volts: float) -> float | None:
    """Steady-state rotor speed (rad/s) of ``model`` at ``volts``
    (:meth:`flightmix.model._motor.RotorModel.omega`); 0 below the no-load voltage; None if the
    constants are not physical."""
    return model.omega(volts) if model.physical else None


def build_context(
    params: ParamSet,
    board: Board,
    airframe: ExpectedAirframe | None,
    present: frozenset[str] | None = None,
    skipped: frozenset[str] = frozenset(),
    mixer: Mixer | None = None,
) -> Context:
    """Initialise the firmware-equivalent mixer from ``params`` and derive what the rules need.

    ``params`` must hold only board parameters with valid header codes (the caller reports and
    removes the others). ``present`` are the names the file gives (default: those of ``params``).
    ``mixer``: the one already built from ``params``, if any (then not built again).
    """
    mixer = Mixer(params) if mixer is None else mixer
    primary_id = params.int_value("PRIMARY_MIXER")
    secondary_id = params.int_value("SECONDARY_MIXER")
    use_mp = params.int_value("USE_MOTOR_PARAM") != 0
    fw_flag = params.int_value("FIXED_WING") != 0
    if mixer.primary is None:
        types: tuple[OutputType, ...] = (OutputType.AUX,) * N_MIXER_OUTPUTS
        primary = np.zeros((10, 10))
        secondary = None
    else:
        types = mixer.primary.output_types
        primary = np.array(mixer.primary.matrix, dtype=np.float64)
        secondary = (
            None
            if mixer.secondary is None or mixer.secondary is mixer.primary
            else np.array(mixer.secondary.matrix, dtype=np.float64)
        )
    kind, expected_fw = vehicle_kind(primary_id, types, airframe)
    axis_param = params.int_value("RC_F_AXIS")
    axis = axis_param if axis_param in (0, 1, 2) else 2
    sign = -1.0 if axis == 2 else 1.0
    t_max = max_thrust(params) if use_mp else None
    ctx = Context(
        params=params,
        present=frozenset(params) if present is None else present,
        board=board,
        airframe=airframe,
        mixer=mixer if mixer.primary is not None else None,
        primary_id=primary_id,
        secondary_id=secondary_id,
        use_motor_param=use_mp,
        fixed_wing_flag=fw_flag,
        types=types,
        rates=tuple(mixer.pwm_rate_hz),
        primary=primary,
        secondary=secondary,
        kind=kind,
        expected_fixed_wing=expected_fw,
        throttle_axis=axis,
        throttle_sign=sign,
        t_max=t_max,
        hover=None,
        probe=_mixer_without_idle(params) if mixer.primary is not None else None,
        skipped=skipped,
    )
    hover = hover_point(ctx)
    return replace(ctx, hover=hover)


def _mixer_without_idle(params: ParamSet) -> Mixer:
    return Mixer(params.updated({"MOTOR_IDLE_THR": 0.0}))


def hover_point(ctx: Context) -> Hover | None:
    """The hover point (see the module docstring), or None when it has no meaning: not a
    multirotor on the multirotor path, no motors, or no maximum thrust for a physical mixer."""
    if ctx.probe is None or not ctx.multirotor or not ctx.motors:
        return None
    mixer = ctx.probe
    battery = ctx.value("BATT_VOLT_MAX")
    model = ctx.airframe.airframe if ctx.airframe is not None else None
    if model is not None:
        if ctx.physical:
            level = model.mass_kg * GRAVITY
            return _hover_at(ctx, mixer, level, "mass", battery)
        return _normalised_hover(ctx, mixer, model, battery)
    if ctx.physical:
        if ctx.t_max is None:
            return None
        return _hover_at(ctx, mixer, NOMINAL_HOVER_THROTTLE * ctx.t_max, "nominal", battery)
    return _hover_at(ctx, mixer, NOMINAL_HOVER_THROTTLE, "nominal", battery)


def _command(ctx: Context, level: float) -> NDArray[np.float64]:
    u = np.zeros(10)
    u[ctx.throttle_axis] = ctx.throttle_sign * level
    return u


def _hover_at(
    ctx: Context,
    mixer: Mixer,
    level: float,
    basis: Literal["mass", "nominal"],
    battery: float,
    reachable: bool | None = None,
) -> Hover:
    u = _command(ctx, level)
    out = mixer.mix(u, override="both", armed=True, battery_voltage=max(battery, 1e-3))
    dot = u @ ctx.primary
    outputs = np.array(out.raw[:N_MIXER_OUTPUTS], dtype=np.float64)
    if reachable is None:
        reachable = not (basis == "mass" and out.max_output > 1.0 + 1e-6)
    return Hover(u, level, basis, dot, outputs, float(out.max_output), reachable)


def rotor_thrusts(model: Airframe, outputs: NDArray[np.float64], volts: float) -> float:
    """Upward thrust (N) of the airframe's rotors when their outputs are ``outputs`` (throttle
    0..1 each, indexed by mixer output) at ``volts``, by the steady-state motor model."""
    total = 0.0
    for i, rotor in enumerate(model.rotors):
        if not 0 <= rotor.output < len(outputs):
            continue
        prop = model.rotor_propeller(i)
        motor = model.rotor_motor(i)
        rotor_model = RotorModel.of(prop, motor, model.air_density)
        omega = motor_speed(rotor_model, float(outputs[rotor.output]) * volts)
        if omega is None:
            continue
        up = -float(rotor.axis[2]) / max(1e-12, float(np.linalg.norm(rotor.axis)))
        total += prop.thrust_gain(model.air_density) * omega**2 * up
    return total


def _normalised_hover(ctx: Context, mixer: Mixer, model: Airframe, battery: float) -> Hover:
    """Sweep the throttle 0..1 and take the first command whose thrust lifts the mass."""
    levels = np.linspace(0.0, 1.0, 1001)
    commands = np.zeros((levels.size, 10))
    commands[:, ctx.throttle_axis] = ctx.throttle_sign * levels
    batch = mixer.mix_batch(commands, override="both", armed=True, battery_voltage=battery)
    volts = model.battery_max_v
    weight = model.mass_kg * GRAVITY
    thrust = np.array(
        [rotor_thrusts(model, batch.raw[k, :N_MIXER_OUTPUTS].astype(np.float64), volts)
         for k in range(levels.size)]
    )  # fmt: skip
    enough = np.nonzero(thrust >= weight)[0]
    if enough.size == 0:
        return _hover_at(ctx, mixer, 1.0, "mass", battery, reachable=False)
    k = int(enough[0])
    if k > 0:  # interpolate between the two sweep points
        t0, t1 = thrust[k - 1], thrust[k]
        frac = (weight - t0) / (t1 - t0) if t1 > t0 else 1.0
        level = float(levels[k - 1] + frac * (levels[k] - levels[k - 1]))
    else:
        level = 0.0
    return _hover_at(ctx, mixer, level, "mass", battery, reachable=True)
