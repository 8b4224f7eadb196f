"""The parameters of the board, the bottom layer every other package stands on.

The schema (:mod:`flightmix.params._schema`: names, types and defaults of all 333 parameters,
read from ``data/parameters.tsv``), the mixer names and ids (:mod:`flightmix.params._names`),
the value :class:`~flightmix.params.ParamSet`, and the parameter files rosflight_io
loads and saves (:mod:`flightmix.params._grammar`, :mod:`flightmix.params._paramfile`). It imports
only the utilities (errors, textio, yamlnodes, atomic).

The file functions below are imported on first use (PEP 562), so that reading the schema loads
no YAML.
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.params._grammar import Entry, compose_entries, read_entry
    from flightmix.params._loading import load_instructions
    from flightmix.params._names import (
        CANNED_NAMES,
        CUSTOM_MIXER_ID,
        FIRMWARE_NAMES,
        FIXED_WING_IDS,
        mixer_name_hint,
    )
    from flightmix.params._paramfile import (
        dumps_params,
        load_params,
        loads_params,
        real32_text,
        save_params,
    )
    from flightmix.params._paramset import ParamSet
    from flightmix.params._schema import (
        FLOAT32_MAX,
        KIND_OF_CODE,
        MAX_NAME_LENGTH,
        N_INPUTS,
        N_MIXER_OUTPUTS,
        N_OUTPUTS,
        SCHEMA,
        ParamValue,
        coerce_value,
        mixer_param,
        output_type_param,
        pwm_rate_param,
        short,
        spec_of,
        to_float32,
    )

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "CANNED_NAMES": "flightmix.params._names",
    "CUSTOM_MIXER_ID": "flightmix.params._names",
    "FIRMWARE_NAMES": "flightmix.params._names",
    "FIXED_WING_IDS": "flightmix.params._names",
    "FLOAT32_MAX": "flightmix.params._schema",
    "KIND_OF_CODE": "flightmix.params._schema",
    "MAX_NAME_LENGTH": "flightmix.params._schema",
    "N_INPUTS": "flightmix.params._schema",
    "N_MIXER_OUTPUTS": "flightmix.params._schema",
    "N_OUTPUTS": "flightmix.params._schema",
    "SCHEMA": "flightmix.params._schema",
    "Entry": "flightmix.params._grammar",
    "ParamSet": "flightmix.params._paramset",
    "ParamValue": "flightmix.params._schema",
    "coerce_value": "flightmix.params._schema",
    "compose_entries": "flightmix.params._grammar",
    "dumps_params": "flightmix.params._paramfile",
    "load_instructions": "flightmix.params._loading",
    "load_params": "flightmix.params._paramfile",
    "loads_params": "flightmix.params._paramfile",
    "mixer_name_hint": "flightmix.params._names",
    "mixer_param": "flightmix.params._schema",
    "output_type_param": "flightmix.params._schema",
    "pwm_rate_param": "flightmix.params._schema",
    "read_entry": "flightmix.params._grammar",
    "real32_text": "flightmix.params._paramfile",
    "save_params": "flightmix.params._paramfile",
    "short": "flightmix.params._schema",
    "spec_of": "flightmix.params._schema",
    "to_float32": "flightmix.params._schema",
}

__all__ = [
    "CANNED_NAMES",
    "CUSTOM_MIXER_ID",
    "FIRMWARE_NAMES",
    "FIXED_WING_IDS",
    "FLOAT32_MAX",
    "KIND_OF_CODE",
    "MAX_NAME_LENGTH",
    "N_INPUTS",
    "N_MIXER_OUTPUTS",
    "N_OUTPUTS",
    "SCHEMA",
    "Entry",
    "ParamSet",
    "ParamValue",
    "coerce_value",
    "compose_entries",
    "dumps_params",
    "load_instructions",
    "load_params",
    "loads_params",
    "mixer_name_hint",
    "mixer_param",
    "output_type_param",
    "pwm_rate_param",
    "read_entry",
    "real32_text",
    "save_params",
    "short",
    "spec_of",
    "to_float32",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.params' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
