"""Conversions between airframe formats, all through the one :class:`~flightmix.design.Airframe`.

:func:`detect` names the format of a text from its content (one line of error asking for
``--from`` when it cannot tell); :func:`convert_text` reads with one format's reader, checks the
airframe (:meth:`Airframe.checked`) and writes with another's writer, collecting what each step
lost; :func:`convert_file` does it from file to file, writing atomically.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from flightmix.errors import FlightmixError, FormatError, OutputExistsError, located
from flightmix.formats import _ardupilot as ardupilot
from flightmix.formats import _betaflight as betaflight
from flightmix.formats import _flightmix_file as flightmix_file
from flightmix.formats import _px4 as px4
from flightmix.formats import _roscopter as roscopter
from flightmix.formats import _rosflight as rosflight
from flightmix.formats import _rosflight_sim as rosflight_sim
from flightmix.formats._base import Read, Written
from flightmix.model import Airframe

__all__ = [
    "FORMATS",
    "Conversion",
    "companion_path",
    "convert_file",
    "convert_text",
    "detect",
    "read_as",
]

Reader = Callable[[str, str, str], Read]
Writer = Callable[[Airframe, Mapping[str, Any]], Written]


def _read_ardupilot(text: str, source: str, name: str) -> Read:
    if re.search(r"MotorsMatrix\s*:\s*add_motor_raw", text):
        return ardupilot.read_lua(text, source, name)
    return ardupilot.read_params(text, source, name)


#: Format name -> (reader, writer, what it is).
FORMATS: Mapping[str, tuple[Reader, Writer, str]] = {
    "flightmix": (flightmix_file.read, flightmix_file.write, "flightmix airframe file (YAML)"),
    "roscopter": (roscopter.read, roscopter.write, "roscopter multirotor_frame_config.yaml"),
    "rosflight-sim": (
        rosflight_sim.read,
        rosflight_sim.write,
        "rosflight_sim multirotor dynamics (ROS 2 parameter file)",
    ),
    "px4": (px4.read, px4.write, "PX4 CA_* parameters (QGroundControl .params file)"),
    "ardupilot": (
        _read_ardupilot,
        ardupilot.write,
        "ArduPilot Lua motor matrix (write, read) or FRAME_CLASS/FRAME_TYPE parameters (read)",
    ),
    "betaflight": (betaflight.read, betaflight.write, "Betaflight mmix lines (CLI diff all)"),
    "rosflight": (rosflight.read, rosflight.write, "ROSflight parameter file (rosflight_io)"),
}
#: Output file extensions that name a format on their own.
EXTENSIONS: Mapping[str, str] = {".lua": "ardupilot", ".params": "px4"}


@dataclass(frozen=True)
class Conversion:
    """A conversion: the formats, the airframe in between, the text written and what was lost
    (reading, then writing) with the warnings of both steps."""

    source: str
    source_format: str
    target_format: str
    airframe: Airframe
    text: str
    lost: tuple[str, ...]
    warnings: tuple[str, ...]
    companion: tuple[str, str] | None = None
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix convert --json``)."""
        return {
            "source": self.source,
            "from": self.source_format,
            "to": self.target_format,
            "airframe": self.airframe.name,
            "rotors": len(self.airframe.rotors),
            "surfaces": len(self.airframe.surfaces),
            "outputs": sorted(self.airframe.outputs()),
            "lost": list(self.lost),
            "warnings": list(self.warnings),
            "notes": list(self.notes),
        }


def _yaml_kind(text: str) -> str | None:
    import yaml

    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except (yaml.YAMLError, RecursionError):
        return None
    if isinstance(root, MappingNode):
        keys = {k.value for k, _ in root.value if isinstance(k, ScalarNode)}
        if any(isinstance(k, str) and k.startswith("/") for k in keys):
            return "rosflight-sim"
        if keys & {"num_motors", "motor_positions"}:
            return "roscopter"
        if keys & {"flightmix_airframe", "rotors", "surfaces", "mass_kg"}:
            return "flightmix"
        return None
    if (
        isinstance(root, SequenceNode)
        and root.value
        and all(
            isinstance(item, MappingNode)
            and any(isinstance(k, ScalarNode) and k.value == "name" for k, _ in item.value)
            for item in root.value
        )
    ):
        return "rosflight"
    return None


def detect(text: str, source: str) -> str:
    """The format of ``text`` judged from its content.

    Raises
    ------
    FormatError
        No format or several match: one line asking for ``--from``.
    """
    found = []
    kind = _yaml_kind(text)
    if kind is not None:
        found.append(kind)
    if betaflight.looks_like(text):
        found.append("betaflight")
    if re.search(r"MotorsMatrix\s*:\s*add_motor_raw", text):
        found.append("ardupilot")
    names = set(re.findall(r"^\s*(?:\d+\s+\d+\s+)?([A-Z][A-Z0-9_]*)[\s,]", text, re.MULTILINE))
    if "CA_ROTOR_COUNT" in names:
        found.append("px4")
    if "FRAME_CLASS" in names:
        found.append("ardupilot")
    found = list(dict.fromkeys(found))
    if len(found) == 1:
        return found[0]
    choices = ", ".join(FORMATS)
    if not found:
        raise FormatError(
            located(
                source,
                None,
                f"cannot tell the format from the content; name it with --from ({choices})",
            )
        )
    raise FormatError(
        located(
            source,
            None,
            f"looks like {' and '.join(found)}; name the format with --from ({choices})",
        )
    )


def _format(name: str, what: str) -> str:
    if name not in FORMATS:
        raise FormatError(f"{what}: unknown format {name!r}; expected one of {', '.join(FORMATS)}")
    return name


def read_as(
    text: str,
    source: str,
    fmt: str | None = None,
    *,
    mass_kg: float | None = None,
    battery_v: float | None = None,
) -> tuple[str, Read]:
    """Read ``text`` with the reader of ``fmt`` (detected when ``None``); the airframe is
    named after the file where the format has no name. Returns ``(format, Read)``.

    ``mass_kg`` (kg) and ``battery_v`` (V), when given, replace the airframe's mass and battery
    voltage (``convert --mass-kg/--battery-v``); the PX4 reader chooses its invented propeller
    for that battery, so that every rotor keeps its thrust at full command.
    """
    fmt = detect(text, source) if fmt is None else _format(fmt, "--from")
    name = os.path.splitext(os.path.basename(source))[0] or "airframe"
    for value, option in ((mass_kg, "--mass-kg"), (battery_v, "--battery-v")):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise FormatError(f"{option}: expected a number above 0, got {value:g}")
    if fmt == "px4":
        return fmt, px4.read(text, source, name, mass_kg=mass_kg, battery_v=battery_v)
    read = FORMATS[fmt][0](text, source, name)
    af = read.airframe
    if mass_kg is not None:
        af = dataclasses.replace(af, mass_kg=mass_kg)
    if battery_v is not None:
        af = dataclasses.replace(af, battery_max_v=battery_v)
    if af is not read.airframe:
        read = dataclasses.replace(read, airframe=af)
    return fmt, read


def convert_text(
    text: str,
    source: str,
    *,
    to: str,
    from_: str | None = None,
    mass_kg: float | None = None,
    battery_v: float | None = None,
) -> Conversion:
    """Convert ``text`` (from ``source``, for messages) to format ``to``; ``mass_kg`` (kg)
    and ``battery_v`` (V) replace what the source holds or what its reader invents.

    Raises
    ------
    FlightmixError
        Unreadable input, an airframe that is wrong, or one the target format cannot hold
        at all (e.g. no lift rotor for Betaflight); one line.
    """
    target = _format(to, "--to")
    fmt, read = read_as(text, source, from_, mass_kg=mass_kg, battery_v=battery_v)
    airframe = read.airframe.checked()
    written = FORMATS[target][1](airframe, read.extras if fmt == target else {})
    lost = tuple(dict.fromkeys(read.lost + written.lost)) if fmt != target else written.lost
    warnings = tuple(dict.fromkeys(read.warnings + airframe.warnings + written.warnings))
    return Conversion(
        source,
        fmt,
        target,
        airframe,
        written.text,
        lost,
        warnings,
        companion=written.companion,
        notes=written.notes,
    )


def target_format(output: str, to: str | None) -> str:
    """The output format: ``to``, else the one the output's extension names (``.lua``,
    ``.params``); a one-line error asking for ``--to`` otherwise."""
    if to is not None:
        return _format(to, "--to")
    ext = os.path.splitext(output)[1].lower()
    if ext in EXTENSIONS:
        return EXTENSIONS[ext]
    raise FormatError(f"{output}: name the output format with --to ({', '.join(FORMATS)})")


def convert_file(
    src: str | os.PathLike[str],
    dst: str | os.PathLike[str],
    *,
    to: str | None = None,
    from_: str | None = None,
    force: bool = False,
    mass_kg: float | None = None,
    battery_v: float | None = None,
) -> Conversion:
    """Convert the file ``src`` into ``dst`` (written atomically; an existing ``dst`` only
    with ``force``). A format that needs a second file (ArduPilot's ``.parm``) gets it beside
    ``dst`` (:func:`companion_path`), under the same rules; neither is written when either
    exists without ``force``."""
    from flightmix.atomic import write_text_atomic
    from flightmix.textio import read_text

    source, text = read_text(src, FormatError)
    target = target_format(os.fspath(dst), to)
    conversion = convert_text(
        text, source, to=target, from_=from_, mass_kg=mass_kg, battery_v=battery_v
    )
    files = [(os.fspath(dst), conversion.text)]
    if conversion.companion is not None:
        files.append((companion_path(dst, conversion.companion[0]), conversion.companion[1]))
    if not force:
        for path, _ in files:
            if os.path.lexists(path):
                raise OutputExistsError(f"{path}: exists; use --force to overwrite")
    for path, text in files:
        try:
            write_text_atomic(path, text, force=force)
        except FlightmixError:
            raise
        except OSError as exc:
            raise FormatError(f"{path}: cannot write: {exc.strerror or exc}") from None
    return conversion


def companion_path(dst: str | os.PathLike[str], extension: str) -> str:
    """Where the second file of a conversion goes: ``dst`` with its extension replaced by
    ``extension`` (``frame.lua`` -> ``frame.parm``), or ``extension`` added when ``dst`` has
    that extension already."""
    root, ext = os.path.splitext(os.fspath(dst))
    return root + extension if ext.lower() != extension else os.fspath(dst) + extension
