"""ROSflight parameter files: written by the design (:func:`flightmix.design_mixer`), read back
into an airframe where the mixer says what the airframe is.

Reading: a canned multirotor primary mixer (1..8) gives its layout from the user guide
(:data:`flightmix.firmware.LAYOUTS`) at the nominal 0.25 m arm; a custom primary mixer
(11) gives one rotor per motor column and one surface per servo column from the effectiveness it
was made for (the pseudo-inverse of its motor and servo columns,
:func:`flightmix.plot._geometry.mixer_effectiveness`): thrust axis ``F / |F|``, position
``F x Q / |F|^2`` (the part perpendicular to the thrust), spin from the drag torque along the
axis. With ``USE_MOTOR_PARAM = 1`` (what ``flightmix design`` writes) the matrix is in newtons
and newton-metres per Omega^2 and the positions come out in metres; a normalised one gives
proportions, scaled to the nominal arm. Not readable: ESC calibration (0), the canned fixed-wing
mixers (9, 10: no geometry), an invalid mixer, a motor column that gives no thrust or no drag
torque (its spin cannot be told). The vehicle mass is never in a parameter file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import FormatError, located
from flightmix.formats._base import NOMINAL_ARM_M, Read, Written
from flightmix.model import (
    DEFAULT_AIR_DENSITY,
    Airframe,
    Motor,
    Propeller,
    Rotor,
    RotorModel,
    Surface,
)

if TYPE_CHECKING:
    from flightmix.firmware import MixerTable

__all__ = ["read", "write"]


@dataclass(frozen=True)
class _Reading:
    """What every step of :func:`read` needs: where the file is, and the parts of the airframe
    the parameter set gives whatever its mixer."""

    source: str
    #: Line of PRIMARY_MIXER in the file (None when the file leaves it at its default).
    line: int | None
    name: str
    propeller: Propeller
    motor: Motor
    battery_max_v: float
    rotor_model: RotorModel

    def error(self, message: str) -> FormatError:
        """A :class:`FormatError` located at the file's PRIMARY_MIXER line."""
        return FormatError(located(self.source, self.line, message))


def read(text: str, source: str, default_name: str) -> Read:
    """Read the airframe a ROSflight parameter file's primary mixer implies (see the module).

    Raises
    ------
    FormatError
        The mixer does not identify an airframe (see the module); one line saying why.
    ParamFileError
        The file is not a valid parameter file.
    """
    from flightmix.firmware import LAYOUTS, Mixer
    from flightmix.params import loads_params

    params = loads_params(text, source)
    line = params.lines.get("PRIMARY_MIXER")
    mixer = Mixer(params)
    table = mixer.primary
    pid = params.int_value("PRIMARY_MIXER")
    if table is None:
        raise FormatError(
            located(
                source,
                line,
                f"PRIMARY_MIXER: {pid} is not a valid mixer: there is no airframe to read",
            )
        )
    shared = RotorModel.from_params(params, DEFAULT_AIR_DENSITY)
    prop, motor = shared.parts()
    reading = _Reading(
        source, line, default_name, prop, motor, params.float_value("BATT_VOLT_MAX"), shared
    )
    lost = [
        "mass: a parameter file has none (1.0 kg assumed)",
        "rotor heights (position along the thrust axis): a mixer does not depend on them",
    ]
    if table.id in LAYOUTS:
        return _canned(reading, table, lost)
    if table.id != 11:
        raise reading.error(
            f"PRIMARY_MIXER: {table.id} ({table.name}) has "
            "no rotor geometry flightmix can read into an airframe"
        )
    return _custom(reading, table, params.int_value("USE_MOTOR_PARAM") != 0, lost)


def _canned(reading: _Reading, table: MixerTable, lost: list[str]) -> Read:
    """The airframe of a canned multirotor mixer: its user-guide layout at the nominal arm."""
    from flightmix.firmware import LAYOUTS

    rotors = []
    for lay in LAYOUTS[table.id]:
        a = math.radians(lay.angle_deg)
        rotors.append(
            Rotor(
                (
                    round(NOMINAL_ARM_M * math.cos(a), 12),
                    round(NOMINAL_ARM_M * math.sin(a), 12),
                    0.0,
                ),
                (0.0, 0.0, -1.0),
                "CCW" if lay.spin == "CCW" else "CW",
                lay.output,
                float(table.pwm_rate_hz[lay.output]),
            )
        )
    lost.insert(
        0,
        f"sizes: the canned {table.name} layout has no arm length (nominal {NOMINAL_ARM_M} m)",
    )
    af = Airframe(
        name=reading.name,
        rotors=tuple(rotors),
        propeller=reading.propeller,
        motor=reading.motor,
        battery_max_v=reading.battery_max_v,
        source=reading.source,
    )
    return Read(af, lost=tuple(lost))


def _custom(reading: _Reading, table: MixerTable, physical: bool, lost: list[str]) -> Read:
    """The airframe of a custom mixer (11): one rotor or surface per actuator column, from the
    effectiveness the mixer was made for (``physical``: ``USE_MOTOR_PARAM = 1``)."""
    from flightmix.model import actuator_columns

    cols = actuator_columns(table)
    if not cols:
        raise reading.error("PRIMARY_MIXER: the custom mixer drives no motor or servo output")
    e = _effectiveness(reading, table, cols, physical, lost)
    rotors, surfaces = _actuators(reading, table, cols, e)
    if not physical and rotors:
        rotors = _at_nominal_arm(rotors)
        lost.insert(
            0,
            "sizes: a normalised mixer (USE_MOTOR_PARAM = 0) holds proportions "
            f"(nominal {NOMINAL_ARM_M} m arm); surface gains in throttle units",
        )
        if surfaces or any(abs(rt.axis[2] + 1.0) > 1e-9 for rt in rotors):
            lost.append(
                "exact geometry: a normalised mixer's per-axis units are not in the file, so "
                "tilted rotors and surfaces come back approximately (the physical form, "
                "USE_MOTOR_PARAM = 1, reads back exactly)"
            )
    lost.append("surface names (servoN) and rotor names")
    matrix = np.asarray(table.matrix, dtype=np.float64)[:6, cols]
    allow = tuple(
        axis for k, axis in ((3, "Qx"), (4, "Qy"), (5, "Qz")) if not np.any(matrix[k] != 0.0)
    )  # a torque the mixer leaves alone
    af = Airframe(
        name=reading.name,
        rotors=tuple(rotors),
        surfaces=tuple(surfaces),
        allow_uncontrolled=allow,
        propeller=reading.propeller,
        motor=reading.motor,
        battery_max_v=reading.battery_max_v,
        source=reading.source,
    )
    return Read(af, lost=tuple(lost))


def _effectiveness(
    reading: _Reading, table: MixerTable, cols: list[int], physical: bool, lost: list[str]
) -> NDArray[np.float64]:
    """The 6 x len(cols) effectiveness a custom mixer was made for, float noise set to 0."""
    from flightmix.firmware import OutputType
    from flightmix.model import table_effectiveness as mixer_effectiveness

    if physical:
        # M = S pinv(B S), S = diag(Omega_max^2 of motors, 1 of servos) (the design's weights):
        # B = pinv(S^-1 M) S^-1, with the shared motor model at full battery (standard rho).
        full = reading.rotor_model.omega(reading.battery_max_v) ** 2
        s = np.array([full if table.output_types[c] == OutputType.MOTOR else 1.0 for c in cols])
        m = np.asarray(table.matrix, dtype=np.float64)[:6, cols]  # input x output
        e = np.linalg.pinv((m / s).T) / s
        if any(table.output_types[c] == OutputType.SERVO for c in cols):
            lost.append(
                "air density the mixer was designed for: not in the file "
                f"({DEFAULT_AIR_DENSITY:g} kg/m^3 "
                "assumed to weigh motors against servos)"
            )
    else:
        e = mixer_effectiveness(table, cols)
    e = np.array(e, dtype=np.float64)
    for k in range(e.shape[1]):  # float noise of the inversion is not a force or torque
        column = e[:, k]
        column[np.abs(column) < 1e-9 * max(float(np.abs(column).max()), 1e-300)] = 0.0
    return e


def _actuators(
    reading: _Reading, table: MixerTable, cols: list[int], e: NDArray[np.float64]
) -> tuple[list[Rotor], list[Surface]]:
    """The rotors and surfaces of a custom mixer's columns ``cols`` (effectiveness ``e``)."""
    from flightmix.firmware import OutputType

    rotors = []
    surfaces = []
    for k, col in enumerate(cols):
        f = e[:3, k]
        q = e[3:6, k]
        rate = float(table.pwm_rate_hz[col])
        if table.output_types[col] == OutputType.SERVO:
            surfaces.append(
                Surface(
                    f"servo{col}",
                    col,
                    (float(q[0]), float(q[1]), float(q[2])),
                    (float(f[0]), float(f[1]), float(f[2])),
                    rate,
                )
            )
            continue
        rotors.append(_rotor(reading, col, f, q, rate, float(np.abs(e).max())))
    return rotors, surfaces


def _rotor(
    reading: _Reading,
    col: int,
    f: NDArray[np.float64],
    q: NDArray[np.float64],
    rate: float,
    largest: float,
) -> Rotor:
    """The rotor of a motor column: force ``f`` and torque ``q`` per unit of output ``col``
    (``largest``: the largest entry of the whole effectiveness, the scale of float noise)."""
    t = float(np.linalg.norm(f))
    if t <= 1e-12 * max(largest, 1e-300):
        raise reading.error(
            f"PRI_MIXER_*_{col}: the mixer's motor on "
            f"output {col} gives no thrust: it does not identify a rotor"
        )
    axis = f / t
    axis[np.abs(axis) < 1e-9] = 0.0  # float noise of the inversion, not a tilt
    axis = axis / np.linalg.norm(axis)
    r = np.cross(f, q) / t**2
    r[np.abs(r) < 1e-9 * max(float(np.abs(r).max()), 1e-300)] = 0.0
    drag = float(q @ axis)
    if abs(drag) <= 1e-9 * max(float(np.linalg.norm(q)), t * 1e-3):
        raise reading.error(
            f"PRI_MIXER_5_{col}: the motor on output {col} "
            "gives no drag torque, so its spin (CCW or CW) cannot be "
            "told"
        )
    return Rotor(
        (float(r[0]) + 0.0, float(r[1]) + 0.0, float(r[2]) + 0.0),
        (float(axis[0]), float(axis[1]), float(axis[2])),
        "CCW" if drag < 0 else "CW",
        col,
        rate,
    )


def _at_nominal_arm(rotors: list[Rotor]) -> list[Rotor]:
    """A normalised mixer's rotors scaled so that the farthest is at the nominal arm."""
    reach = max(math.hypot(*rt.position_m[:2]) for rt in rotors) or 1.0
    scale = NOMINAL_ARM_M / reach
    return [
        Rotor(
            (
                round(rt.position_m[0] * scale, 12),
                round(rt.position_m[1] * scale, 12),
                round(rt.position_m[2] * scale, 12),
            ),
            rt.axis,
            rt.spin,
            rt.output,
            rt.pwm_rate_hz,
        )
        for rt in rotors
    ]


def write(airframe: Airframe, extras: Mapping[str, Any]) -> Written:
    """The parameter file ``flightmix design`` writes for ``airframe`` (physical form; the
    normalised one when rotors have their own motors or propellers, or nothing lifts)."""
    from flightmix.design import design_mixer
    from flightmix.params import dumps_params

    per_rotor = any(r.propeller is not None or r.motor is not None for r in airframe.rotors)
    lifts = any(r.axis[2] < -0.5 for r in airframe.rotors)
    normalised = per_rotor or not lifts
    design = design_mixer(airframe, normalised=normalised)
    lost = [
        "mass, name, rotor names, air density: not parameters of the board (the mixer was "
        "computed with them)"
    ]
    if normalised:
        lost.append(
            "sizes: written in normalised form (USE_MOTOR_PARAM = 0), which holds proportions"
        )
    return Written(dumps_params(design.params), lost=tuple(lost), warnings=tuple(design.warnings))
