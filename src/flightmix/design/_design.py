"""Design a custom mixer from an airframe: the pipeline (matrix, parameters, checks, figures).

The merge policy (``--merge``) is :mod:`flightmix.design._merge`, the report (text and JSON)
:mod:`flightmix.design._report`, the torque authority :mod:`flightmix.analysis._authority`.

:func:`design_mixer` turns an :class:`~flightmix.model.Airframe` into a
:class:`Design`: the mixer as a :class:`~flightmix.MixerTable`, the complete parameter set to
load on the board (:attr:`Design.params`), and a :class:`DesignReport` (controllability, hover
through flightmix's firmware-equivalent mixer, maximum thrust, torque authority).

Two forms (see :mod:`flightmix.design._maths` for the mathematics):

- *physical* (default): ``USE_MOTOR_PARAM = 1``. Mixer inputs are newtons and newton-metres;
  motor outputs are Omega^2 (rad^2/s^2), which the firmware turns into a throttle with its motor
  model; servo outputs are deflections. This is the accurate ROSflight custom mixer.
- *normalised*: ``USE_MOTOR_PARAM = 0``, the units of the canned mixers (Fz in [-1, 0], -1 being
  full thrust on every motor; torques as the canned tables), for controllers tuned on a canned
  mixer. Designing a canned geometry in this form gives the canned applied matrix.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import Authority
from flightmix.design import _maths as maths
from flightmix.design._authority import design_authority
from flightmix.design._gains import Gains, design_gains
from flightmix.design._maths import Controllability
from flightmix.design._report import DesignReport as DesignReport
from flightmix.design._report import HoverReport as HoverReport
from flightmix.design._report import ThrustReport as ThrustReport
from flightmix.errors import DesignError as DesignError  # re-exported (old import path)
from flightmix.errors import expect_type
from flightmix.firmware import (
    BOARDS,
    CUSTOM_MIXER_ID,
    DEFAULT_BOARD,
    DEFAULT_FAILSAFE_THROTTLE,
    NO_SECONDARY_ID,
    Board,
    Mixer,
    MixerTable,
    OutputType,
)
from flightmix.firmware import board as board_named
from flightmix.model import (
    AXIS_NAMES,
    GRAVITY,
    ROTOR_PARAMS,
    Airframe,
    AirframeError,
    Motor,
    Propeller,
    RotorModel,
    effectiveness,
)
from flightmix.model import WRENCH_AXES as AXES
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    SCHEMA,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
    to_float32,
)

__all__ = [
    "Design",
    "DesignError",
    "DesignReport",
    "HoverReport",
    "ThrustReport",
    "design_mixer",
]

#: FAILSAFE_THR as a fraction of the hover stick throttle (:func:`_failsafe_throttle`).
FAILSAFE_OF_HOVER = 0.9
#: A normalised condition number above this gets a warning.
CONDITION_WARNING = 1000.0
#: PWM timer groups (outputs sharing one rate; the highest index written sets it), section 8.
#: Board label -> PWM timer groups, from the one board table (flightmix.firmware._boards).
TIMER_GROUPS: dict[str, tuple[tuple[int, ...], ...]] = {
    b.label: b.timer_groups for b in BOARDS.values()
}
#: The motor-model parameters the design writes, with the airframe value each one holds.
MOTOR_PARAMS: tuple[str, ...] = ("NUM_MOTORS", *ROTOR_PARAMS, "BATT_VOLT_MAX")


# -- the design ---------------------------------------------------------------------------------
#: The end of the secondary-mixer warning of a design not merged into a saved board; a merged
#: one (``--merge``) has been checked against the primary instead.
MERGE_ADVICE = "(use --merge with the board's saved parameters to check)"
MERGED_NOTE = "(checked against the primary of the --merge file)"


@dataclass(frozen=True, eq=False)
class Design:
    """A designed custom mixer.

    Attributes
    ----------
    airframe
        The airframe as designed: checked, axes normalised, and the shared propeller, motor and
        battery voltage rounded to float32, the values written to the board.
    normalised, secondary
        The form (see the module) and whether it is the secondary mixer.
    effectiveness
        Physical effectiveness matrix B, (6, n), rotors then surfaces.
    normalised_effectiveness
        ``diag(1/U) B diag(s)``, (6, n).
    units
        U (6,): N or N m per unit of normalised command.
    full_scale
        s (n,): Omega_max^2 (rad^2/s^2) per rotor, 1 per servo.
    mixer
        The designed mixer (n, 6), actuator x wrench input: Omega^2 or deflection per N / N m
        (physical), or throttle fraction per unit command (normalised).
    controllability
        Rank, condition numbers, controlled and uncontrolled axes, identity check.
    table
        The mixer as the firmware holds it (header and 10 x 10 float32 matrix, input x output).
    params
        The complete parameter set to load (see :func:`design_mixer`).
    actuators
        One description per actuator (label, kind, output, type, rate, geometry), for reports.
    hover, hover_note
        Hover at the vehicle mass through the firmware-equivalent mixer (``None`` without lift),
        and a remark about it.
    thrust
        Maximum thrust (``None`` without rotors).
    authority, authority_nm, authority_note
        The torque authority of the designed mixer (:func:`flightmix.analysis.authority`, the
        figures every command reports, in the mixer's units), the torque (N m, signed) the
        airframe gets at its negative and positive limits, (3, 2), and a remark
        (:func:`flightmix.design._authority.design_authority`).
    warnings
        Everything worth knowing before flying (also in the report).
    gains, gains_note
        The controller gains written to :attr:`params`
        (:func:`flightmix.design._gains.design_gains`), or ``None`` with the reason in
        ``gains_note`` (the firmware defaults stay).
    """

    airframe: Airframe
    normalised: bool
    secondary: bool
    effectiveness: NDArray[np.float64]
    normalised_effectiveness: NDArray[np.float64]
    units: NDArray[np.float64]
    full_scale: NDArray[np.float64]
    mixer: NDArray[np.float64]
    controllability: Controllability
    table: MixerTable
    params: ParamSet
    actuators: tuple[dict[str, Any], ...]
    hover: HoverReport | None
    hover_note: str | None
    thrust: ThrustReport | None
    authority: Authority
    authority_nm: NDArray[np.float64]
    authority_note: str | None
    warnings: tuple[str, ...]
    gains: Gains | None = None
    gains_note: str | None = None

    def merged_into(self, saved: ParamSet) -> tuple[ParamSet, tuple[str, ...]]:
        """``saved`` (a board's saved parameters) with this design written over it; see
        :func:`flightmix.design._merge.merged_into` (the merge policy).

        Raises
        ------
        DesignError
            The design cannot work with the saved parameters.
        """
        from flightmix.design._merge import merged_into

        return merged_into(self, saved)

    @property
    def report(self) -> DesignReport:
        """The :class:`DesignReport`: this design rendered as text and JSON."""
        return DesignReport(self)


def design_mixer(
    airframe: Airframe,
    *,
    normalised: bool = False,
    secondary: bool = False,
    board: str | Board = DEFAULT_BOARD,
    bandwidth_hz: tuple[float | None, float | None] = (None, None),
) -> Design:
    """Design the custom mixer of ``airframe``.

    The effectiveness matrix B (6 x n, :func:`~flightmix.model._effectiveness`) is
    inverted as described in :mod:`flightmix.design._maths`, checked, and laid out input x output
    on the actuators' output channels.

    Parameters
    ----------
    airframe
        The vehicle (:class:`~flightmix.model.Airframe`, e.g. from
        :func:`~flightmix.formats.load_airframe`). It is checked first.
    normalised
        Design in the canned mixers' throttle-fraction units (``USE_MOTOR_PARAM = 0``) instead of
        newtons and newton-metres (``USE_MOTOR_PARAM = 1``).
    secondary
        Make it the secondary mixer (``SECONDARY_MIXER = 11``, ``SEC_MIXER_a_b``).
    board
        The flight controller (a name of :data:`flightmix.firmware.BOARDS`): unused
        outputs take the rate of the actuators on their PWM timer group, and a layout whose
        groups would mix rates or use outputs the board lacks is refused
        (:func:`timer_group_moves`).
    bandwidth_hz
        The controller gains' target bandwidths (roll/pitch, yaw) in Hz; ``None`` keeps the
        default rule of :mod:`flightmix.design._gains`.

    Returns
    -------
    Design
        ``params`` holds: PRIMARY_MIXER = 11 and SECONDARY_MIXER = 255 (or SECONDARY_MIXER = 11),
        USE_MOTOR_PARAM, all 100 matrix entries of the mixer (zeros where unused), the 20 header
        values ``PRI_MIXER_OUT_i`` and ``PRI_MIXER_PWM_i``, NUM_MOTORS, MOTOR_RESISTANCE,
        MOTOR_KV, NO_LOAD_CURRENT, PROP_DIAMETER, PROP_CT, PROP_CQ, BATT_VOLT_MAX (float32, the
        values the matrix was computed with), FIXED_WING, RC_F_AXIS and FAILSAFE_THR
        (:data:`~flightmix.firmware.DEFAULT_FAILSAFE_THROTTLE`, 0.3: the board
        refuses to arm a multirotor until it is in 0..1; change it with ``--set``), and the
        15 controller gains ``PID_{ROLL,PITCH}_{ANG,RATE}_{P,I,D}``, ``PID_YAW_RATE_{P,I,D}``
        designed for the vehicle (:mod:`flightmix.design._gains`; in the mixer's torque unit)
        when it hovers on rotors with every torque axis controlled, else the firmware
        defaults stay (:attr:`Design.gains_note` says why).

    Raises
    ------
    DesignError
        The actuators' PWM timer groups on ``board`` would change what an actuator gets (a
        motor and a servo, or two rates, on one timer), or an actuator is on an output the
        board does not have: the message says which outputs to move.
    AirframeError
        The airframe is wrong (see :meth:`Airframe.checked`) or cannot be controlled: a torque
        axis (Qx, Qy, Qz) not in ``allow_uncontrolled`` is out of reach, or the airframe has
        rotors but no force it can command on its own.

    Examples
    --------
    >>> from flightmix.model import Airframe
    >>> quad = Airframe.from_lists(
    ...     [[0.2, 0.2, 0], [-0.2, 0.2, 0], [-0.2, -0.2, 0], [0.2, -0.2, 0]],
    ...     ["CCW", "CW", "CCW", "CW"], mass_kg=2.0, battery_max_v=16.8)
    >>> d = design_mixer(quad, normalised=True)
    >>> [round(float(x), 4) for x in d.table.matrix[2, :4]]
    [-1.0, -1.0, -1.0, -1.0]
    >>> d.controllability.uncontrolled
    ('Fx', 'Fy')
    """
    expect_type(airframe, Airframe, "airframe", "an Airframe")
    af = _board_exact(airframe.checked())
    warnings = list(af.warnings)
    n_rotors = len(af.rotors)
    props = [af.rotor_propeller(i) for i in range(n_rotors)]
    motors = [af.rotor_motor(i) for i in range(n_rotors)]
    b = effectiveness(af)
    s = maths.full_scale(props, motors, af.air_density, af.battery_max_v, len(af.surfaces))
    b_full = b * s[None, :]
    units = maths.normalising_units(b_full)
    norm = b_full / units[:, None]
    m_norm, _ = maths.truncated_pinv(norm)
    ctrl = maths.analyse(norm, maths.clean(m_norm), b)
    m_norm = maths.clean(m_norm, ctrl.uncontrolled)
    _require_control(af, ctrl, norm, m_norm)
    m_phys = s[:, None] * m_norm / units[None, :]
    mixer = m_norm if normalised else m_phys

    fixed_wing, rc_f_axis = _flight_mode(ctrl, normalised)
    the_board = board_named(board)
    table = _table(af, mixer, the_board)
    if "Fz" not in ctrl.controlled:
        table = _share_servo_rate(table, the_board)
    moves = timer_group_moves(table, the_board)
    if moves:
        raise DesignError(f"{af.source or 'airframe'}: not designed: {'; '.join(moves)}")
    params = _params(af, table, normalised, secondary, fixed_wing, rc_f_axis)
    warnings.extend(_design_warnings(af, ctrl, table, normalised, secondary, fixed_wing))

    primary_form = (
        params if not secondary else _params(af, table, normalised, False, fixed_wing, rc_f_axis)
    )
    hover, hover_note = _hover(af, ctrl, mixer, units, primary_form, normalised)
    thrust = _thrust(af, props, motors) if n_rotors else None
    failsafe = _failsafe_throttle(hover, thrust, normalised, params)
    if failsafe is not None:
        params = params.updated({"FAILSAFE_THR": failsafe})
    pushers = _idle_pushers(af, hover)
    if pushers:
        params = params.updated({"ARM_SPIN_MOTORS": 0})
        warnings.append(
            f"{', '.join(pushers)}: not used in the hover, and with ARM_SPIN_MOTORS = 1 it would "
            f"turn at MOTOR_IDLE_THR = {params.float_value('MOTOR_IDLE_THR'):g} whenever armed "
            "and push the hovering vehicle along its axis (the example quadplane: 6 m in 10 s): "
            "the design writes ARM_SPIN_MOTORS = 0, so armed motors stand still at zero "
            "throttle (they do not spin as a sign of arming); --set ARM_SPIN_MOTORS=1 to keep "
            "them spinning"
        )
    cannot = cannot_hover_warning(af, hover)
    if cannot is not None:
        warnings.append(cannot)
    if thrust is not None and not normalised and "Fz" in ctrl.controlled and thrust.upward_n > 0:
        scale = thrust.firmware_throttle_scale_n
        if abs(scale - thrust.upward_n) > 0.05 * thrust.upward_n:
            warnings.append(
                f"the firmware scales RC throttle to NUM_MOTORS x T_max = {scale:.4g} N, but the "
                f"rotors give at most {thrust.upward_n:.4g} N upward: the RC throttle gain "
                "differs from a plain multirotor's"
            )
    mixing = primary_form.updated({"ARM_SPIN_MOTORS": 0}) if pushers else primary_form
    auth, auth_nm, auth_note = design_authority(airframe.checked(), mixing, hover, normalised)
    gains, gains_note = _gains(af, ctrl, auth_nm, hover, primary_form, bandwidth_hz)
    if gains is not None:
        params = params.updated(gains.params())
    return Design(
        airframe=af,
        normalised=normalised,
        secondary=secondary,
        effectiveness=b,
        normalised_effectiveness=norm,
        units=units,
        full_scale=s,
        mixer=mixer,
        controllability=ctrl,
        table=table,
        params=params,
        actuators=_actuators(af, table),
        hover=hover,
        hover_note=hover_note,
        thrust=thrust,
        authority=auth,
        authority_nm=auth_nm,
        authority_note=auth_note,
        warnings=tuple(dict.fromkeys(warnings)),
        gains=gains,
        gains_note=gains_note,
    )


# -- steps --------------------------------------------------------------------------------------
def _board_exact(af: Airframe) -> Airframe:
    """``af`` with the values the board stores (shared propeller, motor, battery) in float32."""
    p, m = af.propeller, af.motor
    return replace(
        af,
        propeller=Propeller(to_float32(p.diameter_m), to_float32(p.ct), to_float32(p.cq)),
        motor=Motor(
            to_float32(m.resistance_ohm),
            to_float32(m.kv_v_s_per_rad),
            to_float32(m.no_load_current_a),
        ),
        battery_max_v=to_float32(af.battery_max_v),
    )


def _require_control(
    af: Airframe, ctrl: Controllability, norm: NDArray[np.float64], m_norm: NDArray[np.float64]
) -> None:
    """Raise :class:`AirframeError` unless the torques and at least one force are controlled."""
    missing = [a for a in AXES[3:] if a not in ctrl.controlled and a not in af.allow_uncontrolled]
    # Rotors are there to push: an airframe with rotors must command at least one force on its
    # own. (A servo-only airframe, a glider, commands torques only.)
    no_force = bool(af.rotors) and not any(a in ctrl.controlled for a in AXES[:3])
    if not missing and not no_force:
        return
    projection = norm @ m_norm
    hint = ""
    if missing and not no_force:
        hint = f"; if that is intended, add allow_uncontrolled: [{', '.join(missing)}]"
    reasons: list[str] = []
    path = "rotors" if af.rotors else "surfaces"
    spins = {r.spin for r in af.rotors}
    surface_yaw = any(s.torque_per_unit[2] != 0.0 for s in af.surfaces)
    if "Qz" in missing and len(af.rotors) > 1 and len(spins) == 1 and not surface_yaw:
        spin = next(iter(spins))
        other = "CW" if spin == "CCW" else "CCW"
        reasons.append(
            f"every rotor spins {spin} (seen from above), so nothing balances their drag "
            f"torques: no yaw (Qz) control apart from thrust; make about half of them {other}"
        )
        missing.remove("Qz")
        path = "rotors[*].spin"
    if len(af.rotors) >= 2 and any(a in missing for a in ("Qx", "Qy")) and _collinear(af):
        lost = [ax for ax in ("Qx", "Qy") if ax in missing]
        reasons.append(
            "all rotors lie on one line, so the airframe cannot "
            + " or ".join({"Qx": "roll (Qx)", "Qy": "pitch (Qy)"}[ax] for ax in lost)
            + " about it"
        )
        for ax in lost:
            missing.remove(ax)
        path = "rotors[*].position_m"
    for a in missing:
        k = AXES.index(a)
        partners = [
            AXES[j] for j in range(6) if j != k and abs(projection[k, j]) > maths.UNCONTROLLED_BELOW
        ]
        how = f" (it only moves together with {', '.join(partners)})" if partners else ""
        reasons.append(f"no actuator controls {a} ({AXIS_NAMES[k]}){how}")
    if no_force:
        tied = []
        for a in AXES[:3]:
            if a in ctrl.coupled:
                k = AXES.index(a)
                partners = [
                    AXES[j]
                    for j in range(6)
                    if j != k and abs(projection[k, j]) > maths.UNCONTROLLED_BELOW
                ]
                tied.append(f"{a} only moves together with {', '.join(partners)}")
        reasons.append(
            "no force can be commanded on its own (" + "; ".join(tied) + ")"
            if tied
            else "no actuator gives any force (no thrust)"
        )
    raise AirframeError(f"{af.where(path)}: cannot be controlled: {'; '.join(reasons)}{hint}")


def _collinear(af: Airframe) -> bool:
    p = np.array([r.position_m for r in af.rotors], dtype=np.float64)
    d = p - p[0]
    scale = float(np.abs(p).max()) or 1.0
    return bool(np.linalg.matrix_rank(d, tol=1e-9 * scale) <= 1)


def _flight_mode(ctrl: Controllability, normalised: bool) -> tuple[int, int]:
    """(FIXED_WING, RC_F_AXIS) for the design: throttle on Fz when the airframe lifts itself,
    else on Fx; the firmware's fixed-wing path only for a normalised design without lift."""
    lifts = "Fz" in ctrl.controlled
    if lifts:
        axis = 2
    elif "Fx" in ctrl.controlled:
        axis = 0
    elif "Fy" in ctrl.controlled:
        axis = 1
    else:
        axis = 2
    return (1 if normalised and not lifts else 0), axis


def _table(af: Airframe, mixer: NDArray[np.float64], board: Board) -> MixerTable:
    types = [OutputType.AUX] * N_MIXER_OUTPUTS
    rates: list[float | None] = [None] * N_MIXER_OUTPUTS
    matrix = np.zeros((N_INPUTS, N_MIXER_OUTPUTS), dtype=np.float64)
    for j, out in enumerate(af.outputs()):
        matrix[:6, out] = mixer[j]
    for r in af.rotors:
        types[r.output] = OutputType.MOTOR
        rates[r.output] = r.pwm_rate_hz
    for s in af.surfaces:
        types[s.output] = OutputType.SERVO
        rates[s.output] = s.pwm_rate_hz
    # An unused output takes the rate of the actuators on its timer (Varmint groups), so that it
    # does not change their rate; never 0 (the STM32 driver divides by it).
    final: list[float] = []
    for i in range(N_MIXER_OUTPUTS):
        given = rates[i]
        if given is None:
            group = board.group_of(i) if board.has_output(i) else (i,)
            used = {rate for j in group if (rate := rates[j]) is not None}
            given = used.pop() if len(used) == 1 else 50.0
        final.append(to_float32(given))
    return MixerTable(
        "custom", CUSTOM_MIXER_ID, tuple(types), tuple(final), matrix.astype(np.float32)
    )


def _share_servo_rate(table: MixerTable, board: Board) -> MixerTable:
    """A fixed wing's motors on a timer group with servos take the servos' rate: an ESC reads
    50 Hz PWM, and a fixed wing's throttle needs no fast updates (check's pwm-group rules find
    this harmless); a servo driven at a motor's rate would not be."""
    rates = list(table.pwm_rate_hz)
    for group in board.timer_groups:
        servo = {rates[i] for i in group if table.output_types[i] == OutputType.SERVO}
        if len(servo) != 1:
            continue
        rate = servo.pop()
        for i in group:
            if table.output_types[i] == OutputType.MOTOR or table.output_types[i] == OutputType.AUX:
                rates[i] = rate
    return replace(table, pwm_rate_hz=tuple(rates))


def timer_group_moves(table: MixerTable, board: Board) -> list[str]:
    """What to move so that ``table``'s header works on ``board``: one line per problem, none
    when every actuator is on an output the board has and each PWM timer group drives actuators
    of one kind at one rate (the firmware runs a whole group at the rate of its highest output,
    so a motor and a servo, or two rates, on one timer change what one of them gets).

    >>> from flightmix.firmware import canned_mixer
    >>> timer_group_moves(canned_mixer("quad_x"), BOARDS["pixracer-pro"])
    []
    """
    used = {
        i: (table.output_types[i], float(table.pwm_rate_hz[i]))
        for i in range(N_MIXER_OUTPUTS)
        if table.output_types[i] != OutputType.AUX
    }
    free = [g for g in board.timer_groups if not any(i in used for i in g)]
    where = (
        f" (free on the {board.label}: {', '.join(board.group_label(g) for g in free)})"
        if free
        else ""
    )
    out: list[str] = []
    for group in board.timer_groups:
        kinds = {used[i] for i in group if i in used}
        if len({rate for _, rate in kinds}) < 2:
            continue  # one rate: what each actuator asked for is what it gets
        # keep the kind/rate that holds the most outputs of the group; move the others
        count = {k: sum(1 for i in group if used.get(i) == k) for k in kinds}
        keep = max(kinds, key=lambda k: (count[k], k[0] == OutputType.MOTOR))
        movers = [i for i in group if i in used and used[i] != keep]
        listed = ", ".join(f"out{i} ({used[i][0].label} {used[i][1]:g} Hz)" for i in movers)
        out.append(
            f"{board.group_label(group)} share one PWM timer on the {board.label} but "
            f"drive {keep[0].label}s at {keep[1]:g} Hz and {listed}: move {listed} to a timer "
            f"group of {'its' if len(movers) == 1 else 'their'} own{where}"
        )
    beyond = [i for i in used if not board.has_output(i)]
    if beyond:
        out.append(
            f"the {board.label} has outputs 0..{board.n_outputs - 1}: move "
            f"{', '.join(f'out{i} ({used[i][0].label})' for i in beyond)} to an output it has"
        )
    return out


def _params(
    af: Airframe,
    table: MixerTable,
    normalised: bool,
    secondary: bool,
    fixed_wing: int,
    rc_f_axis: int,
) -> ParamSet:
    values: dict[str, object] = {}
    if secondary:
        values["SECONDARY_MIXER"] = CUSTOM_MIXER_ID
    else:
        values["PRIMARY_MIXER"] = CUSTOM_MIXER_ID
        values["SECONDARY_MIXER"] = NO_SECONDARY_ID
    values["USE_MOTOR_PARAM"] = 0 if normalised else 1
    prefix: Literal["PRI", "SEC"] = "SEC" if secondary else "PRI"
    for a in range(N_INPUTS):
        for b in range(N_MIXER_OUTPUTS):
            values[mixer_param(prefix, a, b)] = float(table.matrix[a, b])
    for i in range(N_MIXER_OUTPUTS):
        values[output_type_param(i)] = int(table.output_types[i])
        values[pwm_rate_param(i)] = table.pwm_rate_hz[i]
    values["NUM_MOTORS"] = len(af.rotors)
    values.update(RotorModel.of(af.propeller, af.motor, af.air_density).to_params())
    values["BATT_VOLT_MAX"] = af.battery_max_v
    values["FIXED_WING"] = fixed_wing
    values["RC_F_AXIS"] = rc_f_axis
    # The board refuses to arm a multirotor until FAILSAFE_THR is in 0..1 (firmware default -1):
    # write the documented safe default DEFAULT_FAILSAFE_THROTTLE (0.3, below a typical hover
    # throttle, so the vehicle sinks rather than climbs); ``--set FAILSAFE_THR=...`` changes it.
    values["FAILSAFE_THR"] = DEFAULT_FAILSAFE_THROTTLE
    return ParamSet.from_mapping(values)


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


def _idle_pushers(af: Airframe, hover: HoverReport | None) -> list[str]:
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


def _failsafe_throttle(
    hover: HoverReport | None, thrust: Any, normalised: bool, params: ParamSet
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


def _design_warnings(
    af: Airframe,
    ctrl: Controllability,
    table: MixerTable,
    normalised: bool,
    secondary: bool,
    fixed_wing: int,
) -> list[str]:
    out: list[str] = []
    if ctrl.condition_number > CONDITION_WARNING:
        out.append(
            f"poorly conditioned: condition number {ctrl.condition_number:.3g} (normalised): "
            "small commands need large differences between actuators"
        )
    if not normalised:
        for i, r in enumerate(af.rotors):
            if (r.motor is not None and r.motor != af.motor) or (
                r.propeller is not None and r.propeller != af.propeller
            ):
                out.append(
                    f"{af.where(f'rotors[{i}]')}: has its own motor or propeller, but with "
                    "USE_MOTOR_PARAM = 1 the firmware turns every motor output into a throttle "
                    "with the one shared MOTOR_*/PROP_* model: this rotor's speed will differ "
                    "from the design's (--normalised accounts for it in the mixer instead)"
                )
    if "Fz" not in ctrl.controlled and not normalised:
        out.append(
            "no vertical thrust (a fixed wing): the design keeps FIXED_WING = 0 because the "
            "firmware runs its motor model only on the multirotor path; on that path the RC "
            "sticks are not passed through to the surfaces but become angle/rate setpoints for "
            "the multirotor PID loops, RC throttle goes to Fx (RC_F_AXIS = 0), yaw is cut when "
            "|Fx| < MOTOR_IDLE_THR, REV_AILERON/ELEVATOR/RUDDER are not applied and "
            "FAILSAFE_THR must be in 0..1 to arm; for a fixed wing design it with --normalised "
            "instead (FIXED_WING = 1, like the canned fixed-wing mixers)"
        )
    if fixed_wing:
        out.append(
            "no vertical thrust (a fixed wing): FIXED_WING = 1 and RC_F_AXIS = 0 (throttle on "
            "Fx), as with the canned fixed-wing mixers"
        )
    if secondary:
        out.append(
            "secondary mixer: the firmware uses the primary's header (PRI_MIXER_OUT_i, "
            "PRI_MIXER_PWM_i) and its USE_MOTOR_PARAM for both mixers; the primary must drive "
            f"the same outputs in the same units {MERGE_ADVICE}"
        )
    used_rates = {
        i: (table.output_types[i], table.pwm_rate_hz[i])
        for i in range(N_MIXER_OUTPUTS)
        if table.output_types[i] != OutputType.AUX
    }
    for board, groups in TIMER_GROUPS.items():
        for group in groups:
            rates = {used_rates[i][1] for i in group if i in used_rates}
            if len(rates) > 1:
                listed = ", ".join(
                    f"out{i} {used_rates[i][0].label} {used_rates[i][1]:g} Hz"
                    for i in group
                    if i in used_rates
                )
                out.append(
                    f"{board}: outputs {group[0]}..{group[-1]} share one PWM timer ({listed}): "
                    f"the highest output's rate ({table.pwm_rate_hz[group[-1]]:g} Hz) applies "
                    "to all of them"
                )
        n_outputs = max(max(g) for g in groups) + 1
        beyond = [i for i in used_rates if i >= n_outputs]
        if beyond:
            out.append(
                f"{board} boards have {n_outputs} outputs: "
                f"{', '.join(f'out{i}' for i in beyond)} {'does' if len(beyond) == 1 else 'do'}"
                " not exist there"
            )
    return out


def _wrench_of_outputs(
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


def _hover(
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
        return out, raw, _wrench_of_outputs(af, b, raw, af.battery_max_v)[0]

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
    _, omegas, thrusts = _wrench_of_outputs(af, b, raw, af.battery_max_v)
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


def _gains(
    af: Airframe,
    ctrl: Controllability,
    authority_nm: NDArray[np.float64],
    hover: HoverReport | None,
    params: ParamSet,
    bandwidth_hz: tuple[float | None, float | None],
) -> tuple[Gains | None, str | None]:
    """The controller gains for ``af`` (:func:`flightmix.design._gains.design_gains`) from its
    inertia, the torque authority at hover and the motor lag; ``(None, why)`` when the design
    does not hover on rotors or leaves a torque axis uncontrolled (the defaults stay)."""
    if hover is None or not af.rotors:
        return None, "firmware defaults: no vertical thrust to hover on (a fixed wing)"
    missing = [a for a in AXES[3:] if a not in ctrl.controlled]
    if missing:
        return None, f"firmware defaults: {', '.join(missing)} not controlled"
    auth = [float(np.abs(authority_nm[k]).min()) for k in range(3)]
    if not all(x > 0.0 for x in auth):
        return None, "firmware defaults: no torque authority at hover on some axis"
    unit = _torque_per_unit(af, params, hover.command[2])
    if not all(u > 0.0 for u in unit):
        return None, "firmware defaults: a torque command does not turn the vehicle at hover"
    inertia = (
        None if af.inertia_kg_m2 is None else tuple(float(af.inertia_kg_m2[k][k]) for k in range(3))
    )
    gains = design_gains(
        inertia,
        auth,
        af.motor_time_constant_s,
        bandwidth_hz=bandwidth_hz,
        torque_per_unit_nm=unit,
        mass_kg=af.mass_kg,
        rotor_positions_m=[r.position_m for r in af.rotors],
    )
    return gains, None


def _torque_per_unit(af: Airframe, params: ParamSet, fz: float) -> tuple[float, float, float]:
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
            torque.append(float(_wrench_of_outputs(af, b, raw, af.battery_max_v)[0][3 + k]))
        out.append((torque[0] - torque[1]) / (2.0 * h))
    return out[0], out[1], out[2]


def _thrust(af: Airframe, props: Sequence[Propeller], motors: Sequence[Motor]) -> ThrustReport:
    rho, volts = af.air_density, af.battery_max_v
    per = []
    up = 0.0
    for r, p, m in zip(af.rotors, props, motors, strict=True):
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


def _actuators(af: Airframe, table: MixerTable) -> tuple[dict[str, Any], ...]:
    labels = af.actuator_labels()
    out: list[dict[str, Any]] = []
    for i, r in enumerate(af.rotors):
        out.append(
            {
                "label": labels[i],
                "kind": "rotor",
                "output": r.output,
                "type": "motor",
                "pwm_rate_hz": float(table.pwm_rate_hz[r.output]),
                "spin": r.spin,
                "position_m": list(r.position_m),
                "axis": list(r.axis),
            }
        )
    for j, s in enumerate(af.surfaces):
        out.append(
            {
                "label": labels[len(af.rotors) + j],
                "kind": "surface",
                "output": s.output,
                "type": "servo",
                "pwm_rate_hz": float(table.pwm_rate_hz[s.output]),
                "torque_per_unit": list(s.torque_per_unit),
                "force_per_unit": list(s.force_per_unit),
            }
        )
    return tuple(out)
