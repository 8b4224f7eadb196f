"""Design a custom mixer from an airframe: the pipeline (matrix, parameters, checks, figures).

Its steps are rooms of their own: the mixer matrix and whether it controls the airframe
:mod:`flightmix.design._control`, the table on the board's outputs and its parameters
:mod:`flightmix.design._outputs`, hover and thrust :mod:`flightmix.design._hover`, the gains
:mod:`flightmix.design._gains`. The merge policy (``--merge``) is :mod:`flightmix.design._merge`,
the report (text and JSON) :mod:`flightmix.design._report`, the torque authority
:mod:`flightmix.analysis._authority`.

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

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.analysis import Authority
from flightmix.design._authority import design_authority
from flightmix.design._control import flight_mode, mixer_matrix
from flightmix.design._gains import Gains, design_gains
from flightmix.design._hover import (
    HoverReport,
    ThrustReport,
    cannot_hover_warning,
    failsafe_throttle,
    hover_of,
    idle_pushers,
    max_thrust,
    torque_per_unit,
)
from flightmix.design._maths import Controllability
from flightmix.design._outputs import board_table, mixer_params, timer_group_warnings
from flightmix.design._report import DesignReport as DesignReport
from flightmix.errors import DesignError as DesignError  # re-exported (old import path)
from flightmix.errors import expect_type
from flightmix.firmware import DEFAULT_BOARD, Board, MixerTable
from flightmix.firmware import board as board_named
from flightmix.model import ROTOR_PARAMS, Airframe, Motor, Propeller
from flightmix.model import WRENCH_AXES as AXES
from flightmix.params import ParamSet, to_float32

__all__ = [
    "Design",
    "DesignError",
    "DesignReport",
    "design_mixer",
]

#: A normalised condition number above this gets a warning.
CONDITION_WARNING = 1000.0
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
        The complete parameter set to load: PRIMARY_MIXER = 11 and SECONDARY_MIXER = 255 (or
        SECONDARY_MIXER = 11), USE_MOTOR_PARAM, all 100 matrix entries of the mixer (zeros where
        unused), the 20 header values ``PRI_MIXER_OUT_i`` and ``PRI_MIXER_PWM_i``, NUM_MOTORS,
        MOTOR_RESISTANCE, MOTOR_KV, NO_LOAD_CURRENT, PROP_DIAMETER, PROP_CT, PROP_CQ, BATT_VOLT_MAX
        (float32, the values the matrix was computed with), FIXED_WING, RC_F_AXIS and FAILSAFE_THR
        (:data:`~flightmix.firmware.DEFAULT_FAILSAFE_THROTTLE`, 0.3: the board refuses to arm a
        multirotor until it is in 0..1; change it with ``--set``), and the 15 controller gains
        ``PID_{ROLL,PITCH}_{ANG,RATE}_{P,I,D}``, ``PID_YAW_RATE_{P,I,D}`` designed for the vehicle
        (:mod:`flightmix.design._gains`; in the mixer's torque unit) when it hovers on rotors with
        every torque axis controlled, else the firmware defaults stay (:attr:`Design.gains_note`
        says why).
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

    The effectiveness matrix B is inverted and checked (:mod:`flightmix.design._control`) and
    laid out input x output on the actuators' output channels (:mod:`flightmix.design._outputs`).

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
        The flight controller (a name of :data:`flightmix.firmware.BOARDS`): unused outputs
        take the rate of the actuators on their PWM timer group, and a layout whose groups would
        mix rates or use outputs it lacks is refused (:mod:`flightmix.design._outputs`).
    bandwidth_hz
        The controller gains' target bandwidths (roll/pitch, yaw) in Hz; ``None`` keeps the
        default rule of :mod:`flightmix.design._gains`.

    Returns
    -------
    Design
        The mixer, its table, the parameters to load (:attr:`Design.params`) and its figures.

    Raises
    ------
    DesignError
        The actuators' PWM timer groups on ``board`` would change what an actuator gets (a
        motor and a servo, or two rates, on one timer), or an actuator is on an output the
        board does not have: the message says which outputs to move.
    AirframeError
        The airframe is wrong (see :meth:`Airframe.checked`) or cannot be controlled
        (:func:`flightmix.design._control.require_control`).
    """
    expect_type(airframe, Airframe, "airframe", "an Airframe")
    af = _board_exact(airframe.checked())
    solved = mixer_matrix(af)
    ctrl = solved.controllability
    mixer = solved.normalised if normalised else solved.physical
    fixed_wing, rc_f_axis = flight_mode(ctrl, normalised)
    table = board_table(af, mixer, board_named(board), "Fz" in ctrl.controlled)
    params = mixer_params(af, table, normalised, secondary, fixed_wing, rc_f_axis)
    primary_form = mixer_params(af, table, normalised, False, fixed_wing, rc_f_axis)
    warnings = [*af.warnings, *_design_warnings(af, ctrl, table, normalised, secondary, fixed_wing)]
    hover, hover_note = hover_of(af, ctrl, mixer, solved.units, primary_form, normalised)
    thrust = max_thrust(af) if af.rotors else None
    params, pushers = _hover_settings(af, hover, thrust, normalised, params)
    warnings.extend(_hover_warnings(af, ctrl, hover, thrust, normalised, pushers, params))
    mixing = primary_form.updated({"ARM_SPIN_MOTORS": 0}) if pushers else primary_form
    auth, auth_nm, auth_note = design_authority(airframe.checked(), mixing, hover, normalised)
    gains, gains_note = _gains(af, ctrl, auth_nm, hover, primary_form, bandwidth_hz)
    if gains is not None:
        params = params.updated(gains.params())
    return Design(
        airframe=af,
        normalised=normalised,
        secondary=secondary,
        effectiveness=solved.effectiveness,
        normalised_effectiveness=solved.normalised_effectiveness,
        units=solved.units,
        full_scale=solved.full_scale,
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


def _hover_settings(
    af: Airframe,
    hover: HoverReport | None,
    thrust: ThrustReport | None,
    normalised: bool,
    params: ParamSet,
) -> tuple[ParamSet, list[str]]:
    """``params`` with the settings that follow from the hover: FAILSAFE_THR a little below it
    (:func:`flightmix.design._hover.failsafe_throttle`) and ARM_SPIN_MOTORS = 0 when rotors the
    hover leaves unused would push it along (:func:`flightmix.design._hover.idle_pushers`, the
    labels of those rotors, also returned)."""
    failsafe = failsafe_throttle(hover, thrust, normalised, params)
    if failsafe is not None:
        params = params.updated({"FAILSAFE_THR": failsafe})
    pushers = idle_pushers(af, hover)
    if pushers:
        params = params.updated({"ARM_SPIN_MOTORS": 0})
    return params, pushers


def _hover_warnings(
    af: Airframe,
    ctrl: Controllability,
    hover: HoverReport | None,
    thrust: ThrustReport | None,
    normalised: bool,
    pushers: list[str],
    params: ParamSet,
) -> list[str]:
    """The warnings about the hover: idling pushers (``pushers``), no feasible hover, and the
    firmware's RC throttle scale off the rotors' upward thrust."""
    out: list[str] = []
    if pushers:
        out.append(
            f"{', '.join(pushers)}: not used in the hover, and with ARM_SPIN_MOTORS = 1 it would "
            f"turn at MOTOR_IDLE_THR = {params.float_value('MOTOR_IDLE_THR'):g} whenever armed "
            "and push the hovering vehicle along its axis (the example quadplane: 6 m in 10 s): "
            "the design writes ARM_SPIN_MOTORS = 0, so armed motors stand still at zero "
            "throttle (they do not spin as a sign of arming); --set ARM_SPIN_MOTORS=1 to keep "
            "them spinning"
        )
    cannot = cannot_hover_warning(af, hover)
    if cannot is not None:
        out.append(cannot)
    if thrust is not None and not normalised and "Fz" in ctrl.controlled and thrust.upward_n > 0:
        scale = thrust.firmware_throttle_scale_n
        if abs(scale - thrust.upward_n) > 0.05 * thrust.upward_n:
            out.append(
                f"the firmware scales RC throttle to NUM_MOTORS x T_max = {scale:.4g} N, but the "
                f"rotors give at most {thrust.upward_n:.4g} N upward: the RC throttle gain "
                "differs from a plain multirotor's"
            )
    return out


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
    out.extend(timer_group_warnings(table))
    return out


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
    unit = torque_per_unit(af, params, hover.command[2])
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
