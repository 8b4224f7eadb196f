"""What ``flightmix plot SOURCE`` names: a canned mixer, a parameter file or an airframe file.

:func:`load_source` resolves the argument with the input resolver below the pictures
(:func:`flightmix.resolve.load_source`: the firmware-equivalent :class:`~flightmix.Mixer`,
the :class:`~flightmix.model.Vehicle` it acts on and the hover thrust) and adds the
:class:`Layout` to draw: a :class:`PlotSource`. Pure: no matplotlib.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

from flightmix import resolve as resolver
from flightmix.analysis import Authority, SourceKind, VehicleSource, authority
from flightmix.firmware import Mixer
from flightmix.model import Airframe, Vehicle
from flightmix.params import ParamSet
from flightmix.plot import PlotError
from flightmix.plot._geometry import Layout, airframe_layout, canned_layout, params_layout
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
    """A thing to draw, resolved: the source (:class:`~flightmix.analysis.VehicleSource`,
    whose attributes it also answers: ``kind``, ``name``, ``mixer``, ``vehicle``, ``hover``,
    ``hover_note``, ``rho``, ``battery_v``, ``mixer_error``) and the top view.

    Attributes
    ----------
    source
        The resolved source.
    layout
        The top view.
    """

    source: VehicleSource
    layout: Layout

    @property
    def kind(self) -> SourceKind:
        """``canned``, ``params`` or ``airframe``."""
        return self.source.kind

    @property
    def name(self) -> str:
        """How to call it (the canned name, or the file's name)."""
        return self.source.name

    @property
    def mixer(self) -> Mixer | None:
        """The firmware-equivalent mixer (``None`` when none can be designed)."""
        return self.source.mixer

    @property
    def vehicle(self) -> Vehicle | None:
        """The vehicle the outputs act on (``None`` without a mixer or vehicle)."""
        return self.source.vehicle

    @property
    def hover(self) -> float | None:
        """Thrust command for the authority plot; ``None``: the motors at 0.5 throttle."""
        return self.source.hover

    @property
    def hover_note(self) -> str | None:
        """How ``hover`` was chosen."""
        return self.source.hover_note

    @property
    def rho(self) -> float:
        """Air density to mix with (kg/m^3)."""
        return self.source.rho

    @property
    def battery_v(self) -> float | None:
        """Battery voltage to mix with (V)."""
        return self.source.battery_v

    @property
    def mixer_error(self) -> str | None:
        """Why there is no mixer or no vehicle, when there is none."""
        return self.source.mixer_error

    def authority(self, directions: int = 180) -> Authority:
        """The torque authority at hover (see :mod:`flightmix.analysis._authority`).

        Raises
        ------
        PlotError
            There is no mixer (an airframe for which none can be designed), or no vehicle to act
            on (a canned mixer with ``USE_MOTOR_PARAM = 1``).
        """
        if self.mixer is None or self.vehicle is None:
            raise PlotError(f"{self.name}: no authority: {self.mixer_error}")
        return authority(
            self.mixer,
            self.vehicle,
            hover=self.hover,
            hover_note=self.hover_note,
            directions=directions,
        )


def plot_source(source: VehicleSource) -> PlotSource:
    """``source`` with its top view: the canned layout, the rotors of a parameter set (canned
    layout or inferred from the matrix), or the airframe to scale (with why it has no mixer)."""
    if source.airframe is not None:
        layout = airframe_layout(source.airframe)
        if source.mixer_error is not None:
            layout = replace(layout, notes=(*layout.notes, source.mixer_error))
    elif source.canned_id is not None:
        layout = canned_layout(source.canned_id)
    else:
        assert source.params is not None
        layout = params_layout(source.params, name=source.name)
    return PlotSource(source, layout)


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
