"""Fly a parameter set before it flies: a 6-DOF simulation with the firmware's controller and
mixer in the loop.

>>> import flightmix
>>> from flightmix.sim import simulate, builtin_scenario   # doctest: +SKIP
>>> result = simulate(params, airframe, builtin_scenario("hover"))   # doctest: +SKIP
>>> result.verdict, result.metrics["hover_throttle"], result.position_m[-1]   # doctest: +SKIP
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.sim._allocation import check_allocator_name
    from flightmix.sim._loop import simulate
    from flightmix.sim._montecarlo import Variation, draw_variant, monte_carlo
    from flightmix.sim._openloop import OpenLoop
    from flightmix.sim._preflight import preflight
    from flightmix.sim._result import SensorModel, SimResult
    from flightmix.sim._scenario import BUILTIN, Event, InitialState, Scenario, builtin_scenario
    from flightmix.sim._scenario_file import load_scenario, loads_scenario
    from flightmix.sim._trace import trace_columns, write_trace
    from flightmix.sim._vehicle import kernel_params, sim_vehicle
    from flightmix.sim._verdict import format_number

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "BUILTIN": "flightmix.sim._scenario",
    "Event": "flightmix.sim._scenario",
    "InitialState": "flightmix.sim._scenario",
    "OpenLoop": "flightmix.sim._openloop",
    "Scenario": "flightmix.sim._scenario",
    "SensorModel": "flightmix.sim._result",
    "SimResult": "flightmix.sim._result",
    "Variation": "flightmix.sim._montecarlo",
    "builtin_scenario": "flightmix.sim._scenario",
    "check_allocator_name": "flightmix.sim._allocation",
    "draw_variant": "flightmix.sim._montecarlo",
    "format_number": "flightmix.sim._verdict",
    "kernel_params": "flightmix.sim._vehicle",
    "load_scenario": "flightmix.sim._scenario_file",
    "loads_scenario": "flightmix.sim._scenario_file",
    "monte_carlo": "flightmix.sim._montecarlo",
    "preflight": "flightmix.sim._preflight",
    "sim_vehicle": "flightmix.sim._vehicle",
    "simulate": "flightmix.sim._loop",
    "trace_columns": "flightmix.sim._trace",
    "write_trace": "flightmix.sim._trace",
}

__all__ = [
    "BUILTIN",
    "Event",
    "InitialState",
    "OpenLoop",
    "Scenario",
    "SensorModel",
    "SimResult",
    "Variation",
    "builtin_scenario",
    "check_allocator_name",
    "draw_variant",
    "format_number",
    "kernel_params",
    "load_scenario",
    "loads_scenario",
    "monte_carlo",
    "preflight",
    "sim_vehicle",
    "simulate",
    "trace_columns",
    "write_trace",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.sim' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
