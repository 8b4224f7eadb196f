"""Parameter sets and the parameter files rosflight_io loads and saves."""

from flightmix.params.paramfile import dumps_params, load_params, loads_params, save_params

__all__ = ["dumps_params", "load_params", "loads_params", "save_params"]
