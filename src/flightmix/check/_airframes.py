"""What an airframe expects of the mixer, for comparing it with the board's mixer.

An ``AIRFRAME`` is a canned layout name (``quad_x``, ``hex_plus``, ``fixedwing``, ...: the
firmware's own table and the layouts of reference section 9) or an airframe file, read by
:func:`flightmix.formats.load_airframe`. Either way :func:`expected_airframe`
gives an :class:`ExpectedAirframe`: the mixing gains each output should have (rows Fx..Qz, one
column per mixer output; only signs and proportions within a row are compared) and a description
of each actuator for messages.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.check._scan import CheckInputError
from flightmix.errors import FlightmixError, MixerError
from flightmix.firmware import CANNED_NAMES, LAYOUTS, canned_id, canned_mixer
from flightmix.model import Airframe, effectiveness
from flightmix.params import N_MIXER_OUTPUTS, mixer_name_hint
from flightmix.textio import stat_refusal

ActuatorKind = Literal["motor", "servo"]

_DIRECTIONS = (
    "front",
    "front-right",
    "right",
    "back-right",
    "back",
    "back-left",
    "left",
    "front-left",
)

_FIXED_WING_ACTUATORS: Mapping[int, tuple[tuple[int, ActuatorKind, str], ...]] = {
    9: ((0, "servo", "aileron"), (1, "servo", "elevator"), (2, "servo", "rudder"),
        (4, "motor", "throttle motor")),
    10: ((0, "servo", "aileron"), (1, "servo", "V-tail servo 1"), (2, "servo", "V-tail servo 2"),
         (4, "motor", "throttle motor")),
}  # fmt: skip


@dataclass(frozen=True)
class Actuator:
    """One actuator of the airframe: its mixer ``output``, ``kind``, a ``label`` for messages
    (``rotor 1 (front-right, CCW)``) and its spin seen from above (rotors only)."""

    output: int
    kind: ActuatorKind
    label: str
    spin: str | None = None


@dataclass(frozen=True, eq=False)
class ExpectedAirframe:
    """An airframe as a mixer should see it.

    Attributes
    ----------
    name
        The layout name or the airframe's name.
    gains
        The mixing gains each output should have, shape (6, 10): rows Fx, Fy, Fz, Qx, Qy, Qz
        (inputs), columns mixer outputs; zero columns for outputs without an actuator. Units are
        arbitrary per row (canned: throttle units; airframe files: Omega^2 per N or N m).
    actuators
        The actuators, by output.
    airframe
        The physical model (mass, motors, propellers) when read from a file, else ``None``.
    gains_physical
        The gains in the form of a mixer designed with the motor model (USE_MOTOR_PARAM = 1),
        when they differ from ``gains`` by more than a scale per row; else ``None``.
    """

    name: str
    gains: NDArray[np.float64]
    actuators: tuple[Actuator, ...]
    airframe: Airframe | None = None
    gains_physical: NDArray[np.float64] | None = None

    def gains_for(self, physical: bool) -> NDArray[np.float64]:
        """The gains to compare with a physical (USE_MOTOR_PARAM = 1) or normalised mixer."""
        if physical and self.gains_physical is not None:
            return self.gains_physical
        return self.gains

    def actuator_at(self, output: int) -> Actuator | None:
        """The actuator wired to ``output``, if any."""
        return next((a for a in self.actuators if a.output == output), None)


def direction_name(angle_deg: float) -> str:
    """``front``, ``front-right``, ... for an angle from the nose, clockwise (top view).

    >>> direction_name(45), direction_name(200), direction_name(-30)
    ('front-right', 'back', 'front-left')
    """
    return _DIRECTIONS[round((angle_deg % 360.0) / 45.0) % 8]


def expected_airframe(
    spec: str | Airframe | ExpectedAirframe | os.PathLike[str],
) -> ExpectedAirframe:
    """The :class:`ExpectedAirframe` for a canned layout name, an airframe file or an
    :class:`~flightmix.model.Airframe`.

    Raises
    ------
    CheckInputError
        An unknown name, ``esc_calibration`` (not an airframe), or a file that cannot be read
        (including when :mod:`flightmix.design` cannot read airframe files).
    """
    if isinstance(spec, ExpectedAirframe):
        return spec
    if isinstance(spec, Airframe):
        return from_airframe(spec)
    text = os.fspath(spec)
    try:
        mixer_id = canned_id(text)
    except MixerError:
        mixer_id = None
    if mixer_id is not None and not os.path.exists(text):
        return from_canned(mixer_id)
    if not os.path.lexists(text) and stat_refusal(text) is None:
        raise CheckInputError(
            f"--airframe {text}: no such file, and not a canned layout"
            f"{mixer_name_hint(text, first=1)}: expected an airframe file or one of "
            f"{', '.join(CANNED_NAMES[1:])}"
        )
    # A file that exists but cannot be read (a symbolic link loop, a directory on the way, no
    # permission, a name too long): the airframe reader says what is wrong with it.
    return from_airframe(_load_airframe_file(text))


def _load_airframe_file(path: str) -> Airframe:
    from flightmix.formats import load_airframe

    try:
        return load_airframe(path).checked()
    except FlightmixError:
        raise
    except (OSError, ValueError) as exc:
        raise CheckInputError(f"{path}: cannot read the airframe: {exc}") from None


def from_canned(mixer_id: int) -> ExpectedAirframe:
    """The airframe of canned mixer ``mixer_id`` (1..10): its own applied table is what a mixer
    for it must look like (up to the scale of each row)."""
    if mixer_id == 0:
        raise CheckInputError(
            "--airframe esc_calibration: ESC calibration is not an airframe; give a layout "
            f"({', '.join(CANNED_NAMES[1:])}) or an airframe file"
        )
    table = canned_mixer(mixer_id)
    gains = np.array(table.matrix[:6], dtype=np.float64)
    actuators: list[Actuator] = []
    if mixer_id in LAYOUTS:
        for i, r in enumerate(LAYOUTS[mixer_id]):
            where = direction_name(r.angle_deg)
            if r.coaxial_upper is not None:
                where += ", upper" if r.coaxial_upper else ", lower"
            actuators.append(
                Actuator(r.output, "motor", f"rotor {i + 1} ({where}, {r.spin})", r.spin)
            )
    else:
        for out, kind, label in _FIXED_WING_ACTUATORS[mixer_id]:
            actuators.append(Actuator(out, kind, label))
    return ExpectedAirframe(CANNED_NAMES[mixer_id], gains, tuple(actuators), None)


def from_airframe(airframe: Airframe) -> ExpectedAirframe:
    """The mixing gains an :class:`~flightmix.model.Airframe` needs: the mixer
    :func:`flightmix.design.design_mixer` designs for it, in both forms (normalised and
    physical: their columns differ by each rotor's full-scale Omega^2), or the plain
    pseudo-inverse of its effectiveness when the design refuses the airframe."""
    from flightmix.design import design_mixer

    try:
        normalised = design_mixer(airframe, normalised=True).table.matrix[:6]
        physical = design_mixer(airframe, normalised=False).table.matrix[:6]
        gains = np.array(normalised, dtype=np.float64)
        gains_physical: NDArray[np.float64] | None = np.array(physical, dtype=np.float64)
    except FlightmixError:
        gains = _pinv_gains(airframe)
        gains_physical = None
    actuators: list[Actuator] = []
    for i, rotor in enumerate(airframe.rotors):
        x, y, z = rotor.position_m
        if math.hypot(x, y) < 1e-9:
            where = "centre"
        else:
            where = direction_name(math.degrees(math.atan2(y, x)))
        twins = [
            r for j, r in enumerate(airframe.rotors)
            if j != i and math.hypot(r.position_m[0] - x, r.position_m[1] - y) < 1e-3
        ]  # fmt: skip
        if twins:
            where += ", upper" if all(z < r.position_m[2] for r in twins) else ", lower"
        name = f"{rotor.name}: " if rotor.name else ""
        actuators.append(
            Actuator(
                rotor.output, "motor", f"rotor {i + 1} ({name}{where}, {rotor.spin})", rotor.spin
            )
        )
    for s in airframe.surfaces:
        actuators.append(Actuator(s.output, "servo", s.name))
    return ExpectedAirframe(airframe.name, gains, tuple(actuators), airframe, gains_physical)


def _pinv_gains(airframe: Airframe) -> NDArray[np.float64]:
    eff = effectiveness(airframe)
    gains = np.zeros((6, N_MIXER_OUTPUTS), dtype=np.float64)
    if eff.shape[1]:
        pinv = np.linalg.pinv(eff)  # (n, 6)
        for col, out in enumerate(airframe.outputs()):
            if 0 <= out < N_MIXER_OUTPUTS:
                gains[:, out] = pinv[col]
    return gains
