"""The model of the vehicle: airframe value, motor and rotor model, constants, effectiveness.

Pure values and maths on numpy arrays. It imports nothing of flightmix but
:mod:`flightmix.errors` and the parameter schema (:mod:`flightmix.params._schema`): no files,
no CLI, no plots.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.errors import AirframeError
    from flightmix.model._airframe import (
        AERO_COEFFICIENTS,
        FORMAT_VERSION,
        UNIT_TOLERANCE,
        Aero,
        AeroControl,
        Airframe,
        Motor,
        Propeller,
        Rotor,
        Spin,
        Surface,
        effectiveness,
        field_line,
        ring_rotors,
    )
    from flightmix.model._constants import (
        AXIS_LABELS,
        AXIS_NAMES,
        DEFAULT_AIR_DENSITY,
        GRAVITY,
        INCH_M,
        INPUT_LABELS,
        MIN_MOTOR_KV,
        ROSFLIGHT_SIM_GRAVITY,
        TORQUE_AXIS_NAMES,
        WRENCH_AXES,
    )
    from flightmix.model._effectiveness import facet_normals, rank, thrust_torque_rows
    from flightmix.model._motor import ROTOR_PARAMS, MotorModel, RotorModel
    from flightmix.model._vehicle import (
        Vehicle,
        actuator_columns,
        table_effectiveness,
        vehicle_of_airframe,
        vehicle_of_table,
    )

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "AERO_COEFFICIENTS": "flightmix.model._airframe",
    "AXIS_LABELS": "flightmix.model._constants",
    "AXIS_NAMES": "flightmix.model._constants",
    "DEFAULT_AIR_DENSITY": "flightmix.model._constants",
    "FORMAT_VERSION": "flightmix.model._airframe",
    "GRAVITY": "flightmix.model._constants",
    "INCH_M": "flightmix.model._constants",
    "INPUT_LABELS": "flightmix.model._constants",
    "MIN_MOTOR_KV": "flightmix.model._constants",
    "ROSFLIGHT_SIM_GRAVITY": "flightmix.model._constants",
    "ROTOR_PARAMS": "flightmix.model._motor",
    "TORQUE_AXIS_NAMES": "flightmix.model._constants",
    "UNIT_TOLERANCE": "flightmix.model._airframe",
    "WRENCH_AXES": "flightmix.model._constants",
    "Aero": "flightmix.model._airframe",
    "AeroControl": "flightmix.model._airframe",
    "Airframe": "flightmix.model._airframe",
    "AirframeError": "flightmix.errors",
    "Motor": "flightmix.model._airframe",
    "MotorModel": "flightmix.model._motor",
    "Propeller": "flightmix.model._airframe",
    "Rotor": "flightmix.model._airframe",
    "RotorModel": "flightmix.model._motor",
    "Spin": "flightmix.model._airframe",
    "Surface": "flightmix.model._airframe",
    "Vehicle": "flightmix.model._vehicle",
    "actuator_columns": "flightmix.model._vehicle",
    "effectiveness": "flightmix.model._airframe",
    "facet_normals": "flightmix.model._effectiveness",
    "field_line": "flightmix.model._airframe",
    "rank": "flightmix.model._effectiveness",
    "ring_rotors": "flightmix.model._airframe",
    "table_effectiveness": "flightmix.model._vehicle",
    "thrust_torque_rows": "flightmix.model._effectiveness",
    "vehicle_of_airframe": "flightmix.model._vehicle",
    "vehicle_of_table": "flightmix.model._vehicle",
}

__all__ = [
    "AERO_COEFFICIENTS",
    "AXIS_LABELS",
    "AXIS_NAMES",
    "DEFAULT_AIR_DENSITY",
    "FORMAT_VERSION",
    "GRAVITY",
    "INCH_M",
    "INPUT_LABELS",
    "MIN_MOTOR_KV",
    "ROSFLIGHT_SIM_GRAVITY",
    "ROTOR_PARAMS",
    "TORQUE_AXIS_NAMES",
    "UNIT_TOLERANCE",
    "WRENCH_AXES",
    "Aero",
    "AeroControl",
    "Airframe",
    "AirframeError",
    "Motor",
    "MotorModel",
    "Propeller",
    "Rotor",
    "RotorModel",
    "Spin",
    "Surface",
    "Vehicle",
    "actuator_columns",
    "effectiveness",
    "facet_normals",
    "field_line",
    "rank",
    "ring_rotors",
    "table_effectiveness",
    "thrust_torque_rows",
    "vehicle_of_airframe",
    "vehicle_of_table",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.model' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
