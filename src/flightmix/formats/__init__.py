"""Other tools' airframe formats, read and written through the one airframe model.

One module per format (``flightmix_file``, ``roscopter``, ``rosflight_sim``, ``px4``,
``ardupilot``, ``betaflight``, ``rosflight``), each with pure ``read(text, source, name)`` and
``write(airframe, extras)`` functions; :mod:`flightmix.formats._convert` detects formats and
converts files; :mod:`flightmix.formats._thrust` converts thrust-curve models. Conventions and
sources: ``docs/formats.md``. The command is ``flightmix convert``
(:mod:`flightmix.cli._convert`).
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.formats._convert import companion_path, convert_file, convert_text
    from flightmix.formats._flightmix_file import dumps_airframe, load_airframe, loads_airframe
    from flightmix.formats._thrust import fit_command

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "companion_path": "flightmix.formats._convert",
    "convert_file": "flightmix.formats._convert",
    "convert_text": "flightmix.formats._convert",
    "dumps_airframe": "flightmix.formats._flightmix_file",
    "fit_command": "flightmix.formats._thrust",
    "load_airframe": "flightmix.formats._flightmix_file",
    "loads_airframe": "flightmix.formats._flightmix_file",
}

__all__ = [
    "companion_path",
    "convert_file",
    "convert_text",
    "dumps_airframe",
    "fit_command",
    "load_airframe",
    "loads_airframe",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.formats' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
