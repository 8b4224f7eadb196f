"""Analyses of a vehicle and its mixer: torque authority at a thrust, the hover point.

Computed once here and returned as frozen result objects; :mod:`flightmix.plot` draws them and
the design report prints them. Imports the model and the firmware-equivalent mixer, never files,
CLI or plots.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.analysis._allocation import (
        TOLD_OF_FAILURES,
        allocator_for,
        analyse,
        collective_for,
        multirotor_of_mixer,
        vehicle_of_source,
    )
    from flightmix.analysis._attainable import sample_polytope, torque_slice, zonotope_halfspaces
    from flightmix.analysis._authority import (
        AXIS_NAMES,
        SATURATION_FACTOR,
        Authority,
        authority,
        limit_text,
        vehicle_of_mixer,
    )
    from flightmix.analysis._layout import Spin, Vector, column_rotors, infer_rotors, spin_breaks
    from flightmix.analysis._redesign import GIVE_UP_CHOICES, failed_airframe, redesign, rotor_text
    from flightmix.analysis._source import SourceKind, VehicleSource

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "AXIS_NAMES": "flightmix.analysis._authority",
    "GIVE_UP_CHOICES": "flightmix.analysis._redesign",
    "SATURATION_FACTOR": "flightmix.analysis._authority",
    "TOLD_OF_FAILURES": "flightmix.analysis._allocation",
    "Authority": "flightmix.analysis._authority",
    "SourceKind": "flightmix.analysis._source",
    "Spin": "flightmix.analysis._layout",
    "Vector": "flightmix.analysis._layout",
    "VehicleSource": "flightmix.analysis._source",
    "allocator_for": "flightmix.analysis._allocation",
    "analyse": "flightmix.analysis._allocation",
    "authority": "flightmix.analysis._authority",
    "collective_for": "flightmix.analysis._allocation",
    "column_rotors": "flightmix.analysis._layout",
    "failed_airframe": "flightmix.analysis._redesign",
    "infer_rotors": "flightmix.analysis._layout",
    "limit_text": "flightmix.analysis._authority",
    "multirotor_of_mixer": "flightmix.analysis._allocation",
    "redesign": "flightmix.analysis._redesign",
    "rotor_text": "flightmix.analysis._redesign",
    "sample_polytope": "flightmix.analysis._attainable",
    "spin_breaks": "flightmix.analysis._layout",
    "torque_slice": "flightmix.analysis._attainable",
    "vehicle_of_mixer": "flightmix.analysis._authority",
    "vehicle_of_source": "flightmix.analysis._allocation",
    "zonotope_halfspaces": "flightmix.analysis._attainable",
}

__all__ = [
    "AXIS_NAMES",
    "GIVE_UP_CHOICES",
    "SATURATION_FACTOR",
    "TOLD_OF_FAILURES",
    "Authority",
    "SourceKind",
    "Spin",
    "Vector",
    "VehicleSource",
    "allocator_for",
    "analyse",
    "authority",
    "collective_for",
    "column_rotors",
    "failed_airframe",
    "infer_rotors",
    "limit_text",
    "multirotor_of_mixer",
    "redesign",
    "rotor_text",
    "sample_polytope",
    "spin_breaks",
    "torque_slice",
    "vehicle_of_mixer",
    "vehicle_of_source",
    "zonotope_halfspaces",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.analysis' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
