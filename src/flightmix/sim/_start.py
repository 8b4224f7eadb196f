"""Where a simulated flight starts: the scenario's initial state, or the airframe's trimmed
glide, as the rigid body's state vector and the kernel's status vector."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from flightmix.design import Airframe
from flightmix.errors import ScenarioError
from flightmix.model import Vehicle
from flightmix.sim import _physics as ph
from flightmix.sim._attitude import quaternion_from_euler
from flightmix.sim._scenario import InitialState, Scenario
from flightmix.sim._vehicle import battery_volts

__all__ = ["initial_state", "starting_point", "trimmed_glide"]


def trimmed_glide(airframe: Airframe, altitude_m: float = 200.0) -> InitialState:
    """The airframe's trimmed glide, wings level, ``altitude_m`` up: the angle of attack where
    the pitching moment is zero (``-cm_0 / cm_alpha``), the speed at which lift and drag
    balance the weight, the descent angle ``atan(C_D / C_L)``, elevator neutral.

    An airframe without an aero block flies in hover physics only (its surfaces give their
    ``torque_per_unit`` at every airspeed): it is released at rest ``altitude_m`` up, which is
    enough to see each surface answer with the right sign.

    Raises
    ------
    ScenarioError
        The airframe has no trimmed glide (no positive lift at the trim angle of attack).
    """
    w = airframe.aero
    if w is None:
        return InitialState(position_m=(0.0, 0.0, -altitude_m))
    alpha = -w.cm_0 / w.cm_alpha if w.cm_alpha else 0.0
    cl = w.cl_0 + w.cl_alpha * alpha
    aspect = w.wing_span_m**2 / w.wing_area_m2
    cd = w.cd_p + cl**2 / (math.pi * w.oswald_efficiency * aspect)
    if not cl > 0.0:
        raise ScenarioError(
            f"{airframe.name}: no trimmed glide (lift coefficient {cl:.3g} at the trim angle of "
            f"attack {math.degrees(alpha):.3g} deg)"
        )
    rho = airframe.air_density
    lift_and_drag = rho * w.wing_area_m2 * math.hypot(cl, cd)
    speed = math.sqrt(2.0 * airframe.mass_kg * airframe.gravity_m_s2 / lift_and_drag)
    gamma = math.atan2(cd, cl)
    return InitialState(
        position_m=(0.0, 0.0, -altitude_m),
        velocity_m_s=(speed * math.cos(gamma), 0.0, speed * math.sin(gamma)),
        euler_rad=(0.0, alpha - gamma, 0.0),
    )


def starting_point(scenario: Scenario, airframe: Airframe) -> InitialState:
    """Where a flight of ``scenario`` starts: its initial state, or the airframe's trimmed
    glide (:func:`trimmed_glide`) when the scenario starts with one."""
    if scenario.start == "trimmed-glide":
        return trimmed_glide(airframe)
    return scenario.initial


def initial_state(
    start: InitialState, vehicle: Vehicle
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The state vector ``x`` (position, velocity, quaternion, rates, then one entry per rotor
    and per surface) and the status vector (``physics.ST_*``) a flight starts from at
    ``start``: on the ground (landed) when the start is at or below it, the battery full."""
    x = np.zeros(13 + vehicle.n_rotors + vehicle.n_surfaces)
    x[0:3] = start.position_m
    x[3:6] = start.velocity_m_s
    x[6:10] = quaternion_from_euler(*start.euler_rad)
    x[10:13] = start.rates_rad_s
    st = np.zeros(ph.N_STATUS)
    if x[2] >= 0.0:
        x[2] = 0.0
        st[ph.ST_LANDED] = 1.0
    st[ph.ST_BATT_V] = battery_volts(vehicle)
    return x, st
