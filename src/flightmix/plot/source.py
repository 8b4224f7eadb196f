"""What ``flightmix plot SOURCE`` names: a canned mixer, a parameter file or an airframe file.

:func:`load_source` resolves the argument with the input resolver below the pictures
(:func:`flightmix.resolve.load_source`: the firmware-equivalent :class:`~flightmix.Mixer`,
the :class:`Plant` it acts on and the hover thrust) and adds the :class:`Layout` to draw: a
:class:`PlotSource`. Pure: no matplotlib.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

from flightmix import resolve as resolver
from flightmix.analysis.authority import Authority, authority
from flightmix.analysis.source import SourceKind, VehicleSource
from flightmix.firmware.mixer import Mixer
from flightmix.model.airframe import Airframe
from flightmix.model.vehicle import Plant
from flightmix.params.paramset import ParamSet
from flightmix.plot import PlotError
from flightmix.plot.geometry import Layout, airframe_layout, canned_layout, params_layout
from flightmix.resolve import canned_params

__all__ = [
    "PlotSource",
    "SourceKind",
    "airframe_source",
    "canned_params",
    "canned_source",
    "load_source",
    "params_source",
]


@dataclass(frozen=True, eq=False)
class PlotSource:
    """A thing to draw, resolved: the vehicle (:class:`~flightmix.analysis.source.VehicleSource`,
    whose attributes it also answers: ``kind``, ``name``, ``mixer``, ``plant``, ``hover``,
    ``hover_note``, ``rho``, ``battery_v``, ``mixer_error``) and the top view.

    Attributes
    ----------
    vehicle
        The resolved vehicle.
    layout
        The top view.
    """

    vehicle: VehicleSource
    layout: Layout

    @property
    def kind(self) -> SourceKind:
        """``canned``, ``params`` or ``airframe``."""
        return self.vehicle.kind

    @property
    def name(self) -> str:
        """How to call it (the canned name, or the file's name)."""
        return self.vehicle.name

    @property
    def mixer(self) -> Mixer | None:
        """The firmware-equivalent mixer (``None`` when none can be designed)."""
        return self.vehicle.mixer

    @property
    def plant(self) -> Plant | None:
        """How the outputs act on the vehicle (``None`` without a mixer or plant)."""
        return self.vehicle.plant

    @property
    def hover(self) -> float | None:
        """Thrust command for the authority plot; ``None``: the motors at 0.5 throttle."""
        return self.vehicle.hover

    @property
    def hover_note(self) -> str | None:
        """How ``hover`` was chosen."""
        return self.vehicle.hover_note

    @property
    def rho(self) -> float:
        """Air density to mix with (kg/m^3)."""
        return self.vehicle.rho

    @property
    def battery_v(self) -> float | None:
        """Battery voltage to mix with (V)."""
        return self.vehicle.battery_v

    @property
    def mixer_error(self) -> str | None:
        """Why there is no mixer or no plant, when there is none."""
        return self.vehicle.mixer_error

    def authority(self, directions: int = 180) -> Authority:
        """The torque authority at hover (see :mod:`flightmix.analysis.authority`).

        Raises
        ------
        PlotError
            There is no mixer (an airframe for which none can be designed), or no plant to act on
        (a canned mixer with ``USE_MOTOR_PARAM = 1``).
        """
        if self.mixer is None or self.plant is None:
            raise PlotError(f"{self.name}: no authority: {self.mixer_error}")
        return authority(
            self.mixer,
            self.plant,
            hover=self.hover,
            hover_note=self.hover_note,
            directions=directions,
            rho=self.rho,
            battery_v=self.battery_v,
        )


def plot_source(vehicle: VehicleSource) -> PlotSource:
    """``vehicle`` with its top view: the canned layout, the rotors of a parameter set (canned
    layout or inferred from the matrix), or the airframe to scale (with why it has no mixer)."""
    if vehicle.airframe is not None:
        layout = airframe_layout(vehicle.airframe)
        if vehicle.mixer_error is not None:
            layout = replace(layout, notes=(*layout.notes, vehicle.mixer_error))
    elif vehicle.canned_id is not None:
        layout = canned_layout(vehicle.canned_id)
    else:
        assert vehicle.params is not None
        layout = params_layout(vehicle.params, name=vehicle.name)
    return PlotSource(vehicle, layout)


def canned_source(name_or_id: str | int) -> PlotSource:
    """A canned mixer, with its nominal layout."""
    return plot_source(resolver.canned_source(name_or_id))


def params_source(params: ParamSet, name: str = "parameters") -> PlotSource:
    """A parameter set: its primary mixer, canned layout or rotors inferred from the matrix."""
    layout = params_layout(params, name=name)
    return PlotSource(resolver.params_source(params, name=name), layout)


def airframe_source(airframe: Airframe, name: str | None = None) -> PlotSource:
    """An airframe: drawn to scale, the mixer designed for it, hover at its weight."""
    return plot_source(resolver.airframe_source(airframe, name=name))


def load_source(text: str | os.PathLike[str]) -> PlotSource:
    """Resolve ``flightmix plot`` 's SOURCE argument (:func:`flightmix.resolve.load_source`)
    and add its top view.

    Raises
    ------
    MixerError
        Neither a canned mixer nor an existing file.
    PlotError
        The file cannot be drawn (invalid primary mixer; airframes unsupported).
    ParamFileError
        A malformed parameter file (from :func:`flightmix.load_params`).
    """
    return plot_source(resolver.load_source(text))
