"""What a command names as its vehicle, resolved: the firmware-equivalent mixer, the vehicle it acts
on and the hover thrust (typed; built by :mod:`flightmix.resolve` from a canned mixer, a
parameter set or an airframe, and read by the analyses, the plots and the command line).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from flightmix.firmware import Mixer
from flightmix.model import DEFAULT_AIR_DENSITY, Airframe, Vehicle
from flightmix.params import ParamSet

__all__ = ["SourceKind", "VehicleSource"]

SourceKind = Literal["canned", "params", "airframe"]


@dataclass(frozen=True, eq=False)
class VehicleSource:
    """A vehicle named by a canned mixer, a parameter set or an airframe, resolved.

    Attributes
    ----------
    kind
        ``canned``, ``params`` or ``airframe``.
    name
        How to call it (the canned name, or the file's name).
    mixer
        The firmware-equivalent mixer (for an airframe: the one
        :func:`flightmix.design.design_mixer` makes); ``None`` when no mixer can be designed.
    vehicle
        The vehicle: how the outputs act on it (``None`` without a mixer, or for a canned mixer
        with ``USE_MOTOR_PARAM = 1``).
    hover
        Thrust command at hover (an airframe's weight, ``Fz = -m g``); ``None``: the motors at
        0.5 throttle.
    hover_note
        How ``hover`` was chosen.
    rho, battery_v
        Air density (kg/m^3) and battery voltage (V; ``None``: BATT_VOLT_MAX) to mix with.
    mixer_error
        Why there is no mixer or no vehicle, when there is none.
    params
        The parameter set (canned or from the file); ``None`` for an airframe.
    airframe
        The airframe, for ``kind == "airframe"``.
    canned_id
        The canned mixer's id, for ``kind == "canned"``.
    """

    kind: SourceKind
    name: str
    mixer: Mixer | None
    vehicle: Vehicle | None
    hover: float | None = None
    hover_note: str | None = None
    rho: float = DEFAULT_AIR_DENSITY
    battery_v: float | None = None
    mixer_error: str | None = None
    params: ParamSet | None = None
    airframe: Airframe | None = None
    canned_id: int | None = None
