"""Custom mixer design from airframe geometry and motor/propeller data.

>>> from flightmix.design import design_mixer   # doctest: +SKIP
>>> from flightmix.formats.flightmix_file import load_airframe   # doctest: +SKIP
>>> design = design_mixer(load_airframe("examples/airframes/quad_x.yaml"))  # doctest: +SKIP
>>> design.table, design.params, design.report  # doctest: +SKIP
"""

from flightmix.design.design import Design, DesignError, DesignReport, design_mixer
from flightmix.model.airframe import (
    Airframe,
    AirframeError,
    Motor,
    Propeller,
    Rotor,
    Surface,
    effectiveness,
    ring_rotors,
)

__all__ = [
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
    "ring_rotors",
]
