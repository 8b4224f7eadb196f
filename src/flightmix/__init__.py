"""flightmix: the ROSflight mixer, exactly as the firmware computes it, and tools around it.

Conventions: body frame NED; mixer inputs ``Fx, Fy, Fz, Qx, Qy, Qz, u6..u9``; matrices laid out
input x output (``matrix[a, b]`` is ``PRI_MIXER_a_b``); rotor spin stated as seen from above.

The names of :data:`__all__` are the public surface. They are imported on first use (PEP 562), so
``import flightmix`` (and ``flightmix --help``) stays fast: numpy and numba load with the first
name that needs them.

>>> import flightmix
>>> flightmix.canned_mixer("quad_x").id
2
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - for type checkers; at run time see __getattr__
    from flightmix.check import CheckReport, Finding, check_file, check_params
    from flightmix.design import Airframe, Design, design_mixer
    from flightmix.errors import FlightmixError, MixerError, ParamError, ParamFileError
    from flightmix.firmware import (
        BatchOutput,
        CommandRecord,
        FlightController,
        Mixer,
        MixerTable,
        MixOutput,
        OffboardCommand,
        OutputType,
        RCFrame,
        StateEstimate,
        StepOutput,
        canned_mixer,
    )
    from flightmix.formats import load_airframe
    from flightmix.params import ParamSet, load_params, save_params
    from flightmix.sim import Scenario, SimResult, builtin_scenario, simulate

__version__ = "0.1.0"

# The module paths before issue 23 still import, with a DeprecationWarning (flightmix._renamed).
from flightmix import _renamed as _renamed_paths

_renamed_paths.install()

#: Where each public name is defined: name -> module.
_EXPORTS: dict[str, str] = {
    "Airframe": "flightmix.design",
    "BatchOutput": "flightmix.firmware",
    "CheckReport": "flightmix.check",
    "Design": "flightmix.design",
    "Finding": "flightmix.check",
    "FlightmixError": "flightmix.errors",
    "MixOutput": "flightmix.firmware",
    "Mixer": "flightmix.firmware",
    "MixerError": "flightmix.errors",
    "MixerTable": "flightmix.firmware",
    "OutputType": "flightmix.firmware",
    "ParamError": "flightmix.errors",
    "ParamFileError": "flightmix.errors",
    "ParamSet": "flightmix.params",
    "canned_mixer": "flightmix.firmware",
    "check_file": "flightmix.check",
    "check_params": "flightmix.check",
    "design_mixer": "flightmix.design",
    "load_airframe": "flightmix.formats",
    "load_params": "flightmix.params",
    "save_params": "flightmix.params",
    "CommandRecord": "flightmix.firmware",
    "FlightController": "flightmix.firmware",
    "OffboardCommand": "flightmix.firmware",
    "RCFrame": "flightmix.firmware",
    "StateEstimate": "flightmix.firmware",
    "StepOutput": "flightmix.firmware",
    "Scenario": "flightmix.sim",
    "SimResult": "flightmix.sim",
    "builtin_scenario": "flightmix.sim",
    "simulate": "flightmix.sim",
}

__all__ = [
    "Airframe",
    "BatchOutput",
    "CheckReport",
    "CommandRecord",
    "Design",
    "Finding",
    "FlightController",
    "FlightmixError",
    "MixOutput",
    "Mixer",
    "MixerError",
    "MixerTable",
    "OffboardCommand",
    "OutputType",
    "ParamError",
    "ParamFileError",
    "ParamSet",
    "RCFrame",
    "Scenario",
    "SimResult",
    "StateEstimate",
    "StepOutput",
    "__version__",
    "builtin_scenario",
    "canned_mixer",
    "check_file",
    "check_params",
    "design_mixer",
    "load_airframe",
    "load_params",
    "save_params",
    "simulate",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
