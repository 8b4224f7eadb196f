"""Pictures of mixers and airframes: top views with the rotors, and torque authority.

Layering: the geometry (:mod:`flightmix.plot._geometry`), where a mixer can reach
(:mod:`flightmix.analysis._authority`) and what a command-line argument names
(:mod:`flightmix.plot._source`) are pure numpy; only :mod:`flightmix.plot._draw` uses matplotlib,
and it imports it inside its functions, so ``import flightmix.plot`` never needs matplotlib.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.errors import PlotError, PlotUnavailableError
    from flightmix.plot._authority_set import check_output, save_attainable_plot
    from flightmix.plot._draw import figure_bytes, render, require_matplotlib
    from flightmix.plot._gallery import make_gallery
    from flightmix.plot._sim_trace import save_trace_plot
    from flightmix.plot._source import load_source

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "PlotError": "flightmix.errors",
    "PlotUnavailableError": "flightmix.errors",
    "check_output": "flightmix.plot._authority_set",
    "figure_bytes": "flightmix.plot._draw",
    "load_source": "flightmix.plot._source",
    "make_gallery": "flightmix.plot._gallery",
    "render": "flightmix.plot._draw",
    "require_matplotlib": "flightmix.plot._draw",
    "save_attainable_plot": "flightmix.plot._authority_set",
    "save_trace_plot": "flightmix.plot._sim_trace",
}

__all__ = [
    "PlotError",
    "PlotUnavailableError",
    "check_output",
    "figure_bytes",
    "load_source",
    "make_gallery",
    "render",
    "require_matplotlib",
    "save_attainable_plot",
    "save_trace_plot",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.plot' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
