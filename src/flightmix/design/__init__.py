"""Custom mixer design from airframe geometry and motor/propeller data.

>>> from flightmix.design import design_mixer   # doctest: +SKIP
>>> from flightmix.formats import load_airframe  # doctest: +SKIP
>>> design = design_mixer(load_airframe("examples/airframes/quad_x.yaml"))  # doctest: +SKIP
>>> design.table, design.params, design.report  # doctest: +SKIP
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.design._degraded import redesigned
    from flightmix.design._design import (
        MERGE_ADVICE,
        MERGED_NOTE,
        Design,
        DesignError,
        design_mixer,
    )
    from flightmix.design._gains import parse_bandwidth
    from flightmix.design._maths import motor_coefficients
    from flightmix.design._report import DesignReport
    from flightmix.model import (
        GRAVITY,
        Airframe,
        AirframeError,
        Motor,
        Propeller,
        Rotor,
        Surface,
        effectiveness,
        ring_rotors,
    )

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "GRAVITY": "flightmix.model",
    "MERGED_NOTE": "flightmix.design._design",
    "MERGE_ADVICE": "flightmix.design._design",
    "Airframe": "flightmix.model",
    "AirframeError": "flightmix.model",
    "Design": "flightmix.design._design",
    "DesignError": "flightmix.design._design",
    "DesignReport": "flightmix.design._report",
    "Motor": "flightmix.model",
    "Propeller": "flightmix.model",
    "Rotor": "flightmix.model",
    "Surface": "flightmix.model",
    "design_mixer": "flightmix.design._design",
    "effectiveness": "flightmix.model",
    "motor_coefficients": "flightmix.design._maths",
    "parse_bandwidth": "flightmix.design._gains",
    "redesigned": "flightmix.design._degraded",
    "ring_rotors": "flightmix.model",
}

__all__ = [
    "GRAVITY",
    "MERGED_NOTE",
    "MERGE_ADVICE",
    "Airframe",
    "AirframeError",
    "Design",
    "DesignError",
    "DesignReport",
    "Motor",
    "Propeller",
    "Rotor",
    "Surface",
    "design_mixer",
    "effectiveness",
    "motor_coefficients",
    "parse_bandwidth",
    "redesigned",
    "ring_rotors",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.design' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
