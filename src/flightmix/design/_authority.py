"""The torque authority of a designed mixer: :func:`flightmix.analysis.authority` (the one
computation every command reports) of the design's primary form, with the torque in N m the
airframe gets at its limits.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flightmix import jit
from flightmix.analysis import Authority, authority, vehicle_of_mixer
from flightmix.design._hover import HoverReport
from flightmix.firmware import Mixer
from flightmix.model import Airframe, vehicle_of_airframe
from flightmix.params import ParamSet

__all__ = ["design_authority"]


def design_authority(
    airframe: Airframe, params: ParamSet, hover: HoverReport | None, normalised: bool
) -> tuple[Authority, NDArray[np.float64], str | None]:
    """The torque authority of a designed mixer (``params``, its primary form), the torque
    (N m) the airframe gets at its limits, and a remark.

    :func:`flightmix.analysis.authority`, the figures ``flightmix authority`` and ``plot
    --authority`` report: what the firmware mixer delivers exactly at the hover thrust
    (``hover``'s command; without one, the thrust command at which the motors average half
    throttle). Physical form: acting on the airframe's vehicle, in N m, which are the torques at
    the limits. Normalised form: on the vehicle the mixer was made for, in its units (the canned
    convention, thrust proportional to throttle); the torques at the limits are then what the
    airframe's rotors give (N m) for those commands. Mixed as Python while numba is not loaded
    (the same bits), so that a design does not load it.

    Returns
    -------
    (Authority, (3, 2) float64, str or None)
        The authority; per torque axis the torque at its negative and positive limit (N m,
        signed); a note about rotors the hover leaves idling.
    """
    mixer = Mixer(params)
    vehicle = (
        vehicle_of_mixer(mixer, name=airframe.name, rho=airframe.air_density,
                         battery_v=airframe.battery_max_v)
        if normalised
        else vehicle_of_airframe(airframe)
    )  # fmt: skip
    fz = None if hover is None else float(hover.command[2])
    result = authority(
        mixer,
        vehicle,
        hover=fz,
        hover_note=None if hover is None else "hover",
        directions=0,
        python_while_cold=True,
    )
    idling = () if hover is None else hover.idling
    note = f"{', '.join(idling)} idling at hover, not counted" if idling else None
    signed = result.axis_limits * np.array([-1.0, 1.0])
    if not normalised:
        return result, signed, note
    # The airframe's torque for the limit commands (hover thrust plus each limit on its axis).
    commands = np.zeros((7, 6))
    commands[:, result.throttle_axis] = result.hover
    for k in range(3):
        commands[1 + 2 * k : 3 + 2 * k, 3 + k] = signed[k]
    with jit.interpreted_while_cold():
        raw = mixer.mix_batch(
            commands, override=0x3, rho=airframe.air_density,  # the primary rows, as authority
            battery_voltage=airframe.battery_max_v,
        ).raw  # fmt: skip
    torque = vehicle_of_airframe(airframe).wrench(raw)[:, 3:6]
    change = torque[1:] - torque[0]
    nm = np.array([[change[2 * k + j, k] for j in range(2)] for k in range(3)])
    return result, np.where(signed == 0.0, 0.0, nm), note
