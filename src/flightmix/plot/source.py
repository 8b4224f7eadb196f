"""What ``flightmix plot SOURCE`` names: a canned mixer, a parameter file or an airframe file.

:func:`load_source` resolves the argument to a :class:`PlotSource`: the :class:`Layout` to draw,
the firmware-equivalent :class:`~flightmix.Mixer` and the :class:`Plant` it acts on (for the
authority plot), and the hover thrust. Pure: no matplotlib.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Literal

import yaml

from flightmix.analysis.authority import (
    Authority,
    AuthorityError,
    authority,
    plant_of_mixer,
)
from flightmix.errors import ArgumentTypeError, MixerError
from flightmix.firmware.canned import FIXED_WING_IDS, canned_id
from flightmix.firmware.mixer import DEFAULT_RHO, Mixer
from flightmix.model.airframe import Airframe, AirframeError
from flightmix.model.constants import GRAVITY
from flightmix.model.vehicle import Plant, plant_of_airframe
from flightmix.params import load_params
from flightmix.params.paramset import ParamSet
from flightmix.plot import PlotError
from flightmix.plot.geometry import Layout, airframe_layout, canned_layout, params_layout
from flightmix.textio import stat_refusal

SourceKind = Literal["canned", "params", "airframe"]


@dataclass(frozen=True, eq=False)
class PlotSource:
    """A thing to draw, resolved.

    Attributes
    ----------
    kind
        ``canned``, ``params`` or ``airframe``.
    name
        How to call it (the canned name, or the file's name).
    layout
        The top view.
    mixer
        The firmware-equivalent mixer (for an airframe: the one :func:`design_mixer` makes);
        ``None`` when no mixer can be designed (the top view is still drawn).
    plant
        How the outputs act on the vehicle (``None`` without a mixer, or for a canned mixer
        with ``USE_MOTOR_PARAM = 1``).
    hover
        Thrust command for the authority plot; ``None``: the motors at 0.5 throttle.
    hover_note
        How ``hover`` was chosen.
    rho, battery_v
        Air density and battery voltage to mix with.
    mixer_error
        Why there is no mixer or no plant, when there is none.
    """

    kind: SourceKind
    name: str
    layout: Layout
    mixer: Mixer | None
    plant: Plant | None
    hover: float | None = None
    hover_note: str | None = None
    rho: float = DEFAULT_RHO
    battery_v: float | None = None
    mixer_error: str | None = None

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


def canned_params(name_or_id: str | int) -> ParamSet:
    """The parameters of a board flying canned mixer ``name_or_id`` (fixed wings: FIXED_WING = 1
    and RC_F_AXIS = 0, throttle on Fx)."""
    mid = canned_id(name_or_id)
    params = ParamSet.empty().updated(
        {"PRIMARY_MIXER": mid, "FIXED_WING": int(mid in FIXED_WING_IDS)}
    )
    if mid in FIXED_WING_IDS:
        params = params.updated({"RC_F_AXIS": 0})
    return params


def canned_source(name_or_id: str | int) -> PlotSource:
    """A canned mixer, with its nominal layout."""
    mixer = Mixer(canned_params(name_or_id))
    assert mixer.primary is not None
    return PlotSource(
        "canned", mixer.primary.name, canned_layout(name_or_id), mixer, plant_of_mixer(mixer)
    )


def params_source(params: ParamSet, name: str = "parameters") -> PlotSource:
    """A parameter set: its primary mixer, canned layout or rotors inferred from the matrix."""
    layout = params_layout(params, name=name)
    mixer = Mixer(params)
    plant: Plant | None = None
    error: str | None = None
    try:
        plant = plant_of_mixer(mixer)
    except AuthorityError as exc:
        error = str(exc)
    return PlotSource("params", name, layout, mixer, plant, mixer_error=error)


def airframe_source(airframe: Airframe, name: str | None = None) -> PlotSource:
    """An airframe: drawn to scale, the mixer designed for it, hover at its weight."""
    if not isinstance(airframe, Airframe):
        raise ArgumentTypeError(f"airframe: expected an Airframe, got {type(airframe).__name__}")
    mixer: Mixer | None = None
    error: str | None = None
    try:
        mixer = Mixer(_designed_params(airframe))
    except AirframeError as exc:
        error = f"no mixer can be designed: {exc}"
    weight = airframe.mass_kg * GRAVITY
    multirotor = any(-r.axis[2] > 0.5 for r in airframe.rotors)
    hover: float | None = -weight if multirotor else None
    note = f"Fz = {-weight:.4g} N: the weight of {airframe.mass_kg:g} kg" if multirotor else None
    layout = airframe_layout(airframe)
    if error is not None:
        layout = replace(layout, notes=(*layout.notes, error))
    return PlotSource(
        "airframe",
        name or airframe.name,
        layout,
        mixer,
        plant_of_airframe(airframe) if mixer is not None else None,
        hover,
        note,
        rho=airframe.air_density,
        battery_v=airframe.battery_max_v,
        mixer_error=error,
    )


def _designed_params(airframe: Airframe) -> ParamSet:
    """The parameters :func:`flightmix.design.design_mixer` writes for ``airframe``."""
    from flightmix.design import design_mixer

    return design_mixer(airframe).params


def load_source(text: str | os.PathLike[str]) -> PlotSource:
    """Resolve ``flightmix plot`` 's SOURCE argument.

    A canned mixer name or id 0..10; else a file: a YAML *sequence* is a parameter file
    (``rosflight_io`` format), anything else an airframe file
    (:func:`flightmix.formats.flightmix_file.load_airframe`).

    Raises
    ------
    MixerError
        Neither a canned mixer nor an existing file.
    PlotError
        The file cannot be drawn (invalid primary mixer; airframes unsupported).
    ParamFileError
        A malformed parameter file (from :func:`flightmix.load_params`).
    """
    arg = os.fspath(text)
    path = Path(arg)
    refused = stat_refusal(arg)  # a loop, a file on the way, a name too long, a NUL
    if refused is not None:
        raise PlotError(f"{arg}: cannot read: {refused}")
    if not os.path.lexists(arg):  # (a dangling link is read, to say so)
        try:
            return canned_source(canned_id(arg))
        except MixerError:
            if os.sep in arg or path.suffix:
                raise PlotError(f"{arg}: no such file") from None
            raise
    if path.is_dir():
        raise PlotError(f"{arg}: is a directory, expected a mixer, a parameter file or an airframe")
    if _looks_like_params(path):
        return params_source(load_params(path), name=path.name)
    return airframe_source(_load_airframe(path), name=path.name)


def _looks_like_params(path: Path) -> bool:
    """A parameter file is a YAML sequence; an airframe file is not (a mapping, TOML, ...).

    The file is read and composed by the readers' own helpers (:func:`flightmix.textio.read_text`,
    :func:`flightmix.yamlnodes.compose`), so a file they refuse (a FIFO, a huge or empty file,
    self-referencing or deeply nested YAML) is refused here with the same one line.
    """
    from flightmix.errors import ParamFileError
    from flightmix.textio import read_text
    from flightmix.yamlnodes import compose

    source, text = read_text(path, ParamFileError)
    try:
        root = compose(text, source, ParamFileError)
    except ParamFileError:
        if text.lstrip().startswith(("-", "[")):
            raise
        return False  # not YAML: the airframe reader says what it is (TOML, ...)
    return isinstance(root, yaml.SequenceNode)


def _load_airframe(path: Path) -> Airframe:
    from flightmix.formats.flightmix_file import load_airframe

    return load_airframe(path)
