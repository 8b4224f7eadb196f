"""The parameters of the board, the bottom layer every other package stands on.

The schema (:mod:`flightmix.params.schema`: names, types and defaults of all 333 parameters,
read from ``data/parameters.tsv``), the mixer names and ids (:mod:`flightmix.params.names`),
the value :class:`~flightmix.params.paramset.ParamSet`, and the parameter files rosflight_io
loads and saves (:mod:`flightmix.params.grammar`, :mod:`flightmix.params.paramfile`). It imports
only the utilities (errors, textio, yamlnodes, atomic).

The file functions below are imported on first use (PEP 562), so that reading the schema loads
no YAML.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - for type checkers; at run time see __getattr__
    from flightmix.params.paramfile import dumps_params, load_params, loads_params, save_params

__all__ = ["dumps_params", "load_params", "loads_params", "save_params"]


def __getattr__(name: str) -> object:
    """Import a parameter-file function on first use (PEP 562)."""
    if name not in __all__:
        raise AttributeError(f"module 'flightmix.params' has no attribute {name!r}")
    value = getattr(_importlib.import_module("flightmix.params.paramfile"), name)
    globals()[name] = value
    return value
