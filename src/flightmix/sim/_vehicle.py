"""The vehicle the simulator flies: an airframe checked for flight, and the kernel's parameters.

The vehicle is the one of the model (:class:`flightmix.model.Vehicle`, its rotor and
surface tables, mass and inertia); :func:`sim_vehicle` builds it from an airframe that can fly
(validated, with an inertia tensor) and :func:`kernel_params` packs what
:mod:`flightmix.sim._physics` integrates with into its parameter vector (``physics.P_*``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import SimError
from flightmix.model import Airframe, Vehicle, vehicle_of_airframe
from flightmix.model import _actuator_tables as tb
from flightmix.sim import _physics as ph

__all__ = ["battery_volts", "kernel_params", "sim_vehicle"]


def sim_vehicle(airframe: Airframe, *, rho: float | None = None) -> Vehicle:
    """The vehicle of ``airframe`` (validated with :meth:`Airframe.checked`) for the simulator.

    Parameters
    ----------
    airframe
        Must give ``inertia_kg_m2``.
    rho
        Air density the vehicle flies in (kg/m^3); default the airframe's ``air_density``.

    Raises
    ------
    SimError
        The airframe has no ``inertia_kg_m2`` (one line naming the file and the field).
    """
    af = airframe.checked()
    if af.inertia_kg_m2 is None:
        where = af.where("inertia_kg_m2")
        raise SimError(
            f"{where}: missing: the simulator needs the inertia tensor (kg m^2), e.g. "
            "inertia_kg_m2: [0.015, 0.015, 0.028] (Jxx, Jyy, Jzz) in a flightmix airframe file "
            "(docs/airframe-format.md)"
        )
    return vehicle_of_airframe(af, rho=rho)


def battery_volts(vehicle: Vehicle) -> float:
    """The open-circuit battery voltage the simulated vehicle flies with (V).

    Raises
    ------
    SimError
        The vehicle was not built from an airframe (no battery, no mass: nothing to fly).
    """
    if vehicle.battery_v is None or vehicle.mass_kg is None or vehicle.inertia_kg_m2 is None:
        raise SimError(
            f"{vehicle.name}: the simulator flies a vehicle built from an airframe "
            "(sim_vehicle): this one has no battery, mass or inertia"
        )
    return vehicle.battery_v


def kernel_params(
    vehicle: Vehicle, wind_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
) -> NDArray[np.float64]:
    """The physics kernel's parameter vector (``physics.P_*``) for ``vehicle`` in the wind
    ``wind_ned`` (m/s, NED).

    Raises
    ------
    SimError
        The vehicle was not built from an airframe (:func:`battery_volts`).
    """
    volts = battery_volts(vehicle)
    p = np.zeros(ph.N_PARAMS)
    p[ph.P_MASS] = vehicle.mass_kg
    p[ph.P_G] = vehicle.gravity_m_s2
    p[ph.P_CD_INDUCED] = vehicle.induced_drag_s_per_m
    p[ph.P_GE : ph.P_GE + 5] = vehicle.ground_effect_n
    p[ph.P_RHO] = vehicle.rho
    p[ph.P_BATT_V] = volts
    p[ph.P_BATT_R] = vehicle.battery_resistance_ohm
    p[ph.P_CDA] = vehicle.drag_area_m2
    p[ph.P_SERVO_TAU] = vehicle.servo_time_constant_s
    p[ph.P_SERVO_RATE] = vehicle.servo_rate_per_s
    p[ph.P_WIND : ph.P_WIND + 3] = wind_ned
    poly = vehicle.rotors[:, tb.R_KT1 : tb.R_C2 + 1]
    p[ph.P_POLY] = 1.0 if poly.size and bool(np.any(poly != 0.0)) else 0.0
    if vehicle.aero is not None:
        p[ph.P_AERO] = 1.0
        p[ph.P_AERO_S : ph.P_AERO_COEF + ph.N_AERO_COEF] = vehicle.aero
    return p
