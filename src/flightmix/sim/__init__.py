"""Fly a parameter set before it flies: a 6-DOF simulation with the firmware's controller and
mixer in the loop.

>>> import flightmix
>>> from flightmix.sim import simulate, builtin_scenario   # doctest: +SKIP
>>> result = simulate(params, airframe, builtin_scenario("hover"))   # doctest: +SKIP
>>> result.verdict, result.metrics["hover_throttle"], result.position_m[-1]   # doctest: +SKIP
"""

from flightmix.sim.loop import SensorModel, SimResult, simulate
from flightmix.sim.scenario import BUILTIN, Event, InitialState, Scenario, builtin_scenario
from flightmix.sim.vehicle import kernel_params, sim_vehicle

__all__ = [
    "BUILTIN",
    "Event",
    "InitialState",
    "Scenario",
    "SensorModel",
    "SimResult",
    "builtin_scenario",
    "kernel_params",
    "sim_vehicle",
    "simulate",
]
