"""The input resolver: a canned mixer name or id, a parameter file or an airframe file named on
the command line becomes a :class:`~flightmix.analysis.VehicleSource` (its
firmware-equivalent mixer, the vehicle it acts on, the hover thrust).

Below the shells: ``flightmix plot`` (:mod:`flightmix.plot._source`, which adds the top view)
and ``flightmix authority`` call :func:`load_source`. An airframe's mixer is the one
:func:`flightmix.design.design_mixer` makes (imported only for an airframe, so resolving a
canned mixer or a parameter file does not load the design package).
"""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from flightmix.analysis import VehicleSource, vehicle_of_mixer
from flightmix.errors import ArgumentTypeError, AuthorityError, MixerError, PlotError
from flightmix.firmware import FIXED_WING_IDS, Mixer, canned_id
from flightmix.model import GRAVITY, Airframe, AirframeError, Vehicle, vehicle_of_airframe
from flightmix.params import ParamSet, load_params
from flightmix.textio import stat_refusal

__all__ = [
    "VehicleSource",
    "airframe_source",
    "canned_params",
    "canned_source",
    "load_source",
    "params_source",
]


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


def canned_source(name_or_id: str | int) -> VehicleSource:
    """A canned mixer."""
    params = canned_params(name_or_id)
    mixer = Mixer(params)
    assert mixer.primary is not None
    vehicle = vehicle_of_mixer(mixer, name=mixer.primary.name)
    return VehicleSource("canned", mixer.primary.name, mixer, vehicle,
                         params=params, canned_id=canned_id(name_or_id))  # fmt: skip


def params_source(params: ParamSet, name: str = "parameters") -> VehicleSource:
    """A parameter set: its primary mixer and the vehicle it was made for."""
    mixer = Mixer(params)
    vehicle: Vehicle | None = None
    error: str | None = None
    try:
        vehicle = vehicle_of_mixer(mixer, name=name)
    except AuthorityError as exc:
        error = str(exc)
    return VehicleSource("params", name, mixer, vehicle, mixer_error=error, params=params)


def airframe_source(airframe: Airframe, name: str | None = None) -> VehicleSource:
    """An airframe: the mixer designed for it, hover at its weight."""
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
    return VehicleSource(
        "airframe",
        name or airframe.name,
        mixer,
        vehicle_of_airframe(airframe) if mixer is not None else None,
        hover,
        note,
        rho=airframe.air_density,
        battery_v=airframe.battery_max_v,
        mixer_error=error,
        airframe=airframe,
    )


def _designed_params(airframe: Airframe) -> ParamSet:
    """The parameters :func:`flightmix.design.design_mixer` writes for ``airframe``."""
    from flightmix.design import design_mixer

    return design_mixer(airframe).params


def load_source(text: str | os.PathLike[str]) -> VehicleSource:
    """Resolve a command's MIXER|PARAMS|AIRFRAME argument.

    A canned mixer name or id 0..10; else a file: a YAML *sequence* is a parameter file
    (``rosflight_io`` format), anything else an airframe file
    (:func:`flightmix.formats.load_airframe`).

    Raises
    ------
    MixerError
        Neither a canned mixer nor an existing file.
    PlotError
        The file cannot be read (a directory, a loop, no such file).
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
    from flightmix.formats import load_airframe

    return load_airframe(path)
