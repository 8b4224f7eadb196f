"""What the ROSflight firmware does: canned tables, the firmware mixer, the controller.

It stands on the parameters (:mod:`flightmix.params`: the schema and ``ParamSet``) and the
model (:mod:`flightmix.model`).
"""

import importlib as _importlib
import typing as _typing

if _typing.TYPE_CHECKING:  # pragma: no cover - at run time see __getattr__
    from flightmix.firmware._boards import (
        BOARDS,
        DEFAULT_BOARD,
        PWM_MAX_HZ,
        Board,
        board,
        rate_kind,
    )
    from flightmix.firmware._canned import LAYOUTS, canned_id, canned_mixer, firmware_derived_matrix
    from flightmix.firmware._controller import max_thrust
    from flightmix.firmware._controller_io import (
        CommandRecord,
        OffboardCommand,
        RCFrame,
        StateEstimate,
        StepOutput,
    )
    from flightmix.firmware._corpus import (
        differences,
        iter_case,
        read_cases,
        record_text,
        result_head,
    )
    from flightmix.firmware._f32 import round_f32
    from flightmix.firmware._flight_controller import FlightController
    from flightmix.firmware._inversion import invert_mixer
    from flightmix.firmware._kernel import matrix_index
    from flightmix.firmware._mix_inputs import AuxLike, parse_override
    from flightmix.firmware._mix_output import BatchOutput, MixOutput
    from flightmix.firmware._mixer import OUTPUT_WARNING_LEVEL, Mixer
    from flightmix.firmware._param_diff import (
        ParamDiff,
        diff_params,
        format_value,
        plan_load,
        push_order,
    )
    from flightmix.firmware._param_effects import (
        REINIT_PARAMS,
        same_value,
        secondary_valid,
        verified_equal,
    )
    from flightmix.firmware._selection import (
        DEFAULT_FAILSAFE_THROTTLE,
        NO_SECONDARY_ID,
        mode_params,
        selection_params,
    )
    from flightmix.firmware._tables import (
        PINV_RELATIVE_THRESHOLD,
        MixerTable,
        OutputType,
        format_matrix,
    )
    from flightmix.model import INPUT_LABELS
    from flightmix.params import CANNED_NAMES, CUSTOM_MIXER_ID, FIRMWARE_NAMES, FIXED_WING_IDS

#: Where each public name is defined: name -> module (imported on first use).
_EXPORTS: dict[str, str] = {
    "BOARDS": "flightmix.firmware._boards",
    "CANNED_NAMES": "flightmix.params",
    "CUSTOM_MIXER_ID": "flightmix.params",
    "DEFAULT_BOARD": "flightmix.firmware._boards",
    "DEFAULT_FAILSAFE_THROTTLE": "flightmix.firmware._selection",
    "FIRMWARE_NAMES": "flightmix.params",
    "FIXED_WING_IDS": "flightmix.params",
    "INPUT_LABELS": "flightmix.model",
    "LAYOUTS": "flightmix.firmware._canned",
    "NO_SECONDARY_ID": "flightmix.firmware._selection",
    "OUTPUT_WARNING_LEVEL": "flightmix.firmware._mixer",
    "PINV_RELATIVE_THRESHOLD": "flightmix.firmware._tables",
    "PWM_MAX_HZ": "flightmix.firmware._boards",
    "REINIT_PARAMS": "flightmix.firmware._param_effects",
    "AuxLike": "flightmix.firmware._mix_inputs",
    "BatchOutput": "flightmix.firmware._mix_output",
    "Board": "flightmix.firmware._boards",
    "CommandRecord": "flightmix.firmware._controller_io",
    "FlightController": "flightmix.firmware._flight_controller",
    "MixOutput": "flightmix.firmware._mix_output",
    "Mixer": "flightmix.firmware._mixer",
    "MixerTable": "flightmix.firmware._tables",
    "OffboardCommand": "flightmix.firmware._controller_io",
    "OutputType": "flightmix.firmware._tables",
    "ParamDiff": "flightmix.firmware._param_diff",
    "RCFrame": "flightmix.firmware._controller_io",
    "StateEstimate": "flightmix.firmware._controller_io",
    "StepOutput": "flightmix.firmware._controller_io",
    "board": "flightmix.firmware._boards",
    "canned_id": "flightmix.firmware._canned",
    "canned_mixer": "flightmix.firmware._canned",
    "diff_params": "flightmix.firmware._param_diff",
    "differences": "flightmix.firmware._corpus",
    "firmware_derived_matrix": "flightmix.firmware._canned",
    "format_matrix": "flightmix.firmware._tables",
    "format_value": "flightmix.firmware._param_diff",
    "invert_mixer": "flightmix.firmware._inversion",
    "iter_case": "flightmix.firmware._corpus",
    "matrix_index": "flightmix.firmware._kernel",
    "max_thrust": "flightmix.firmware._controller",
    "mode_params": "flightmix.firmware._selection",
    "parse_override": "flightmix.firmware._mix_inputs",
    "plan_load": "flightmix.firmware._param_diff",
    "push_order": "flightmix.firmware._param_diff",
    "rate_kind": "flightmix.firmware._boards",
    "read_cases": "flightmix.firmware._corpus",
    "record_text": "flightmix.firmware._corpus",
    "result_head": "flightmix.firmware._corpus",
    "round_f32": "flightmix.firmware._f32",
    "same_value": "flightmix.firmware._param_effects",
    "secondary_valid": "flightmix.firmware._param_effects",
    "selection_params": "flightmix.firmware._selection",
    "verified_equal": "flightmix.firmware._param_effects",
}

__all__ = [
    "BOARDS",
    "CANNED_NAMES",
    "CUSTOM_MIXER_ID",
    "DEFAULT_BOARD",
    "DEFAULT_FAILSAFE_THROTTLE",
    "FIRMWARE_NAMES",
    "FIXED_WING_IDS",
    "INPUT_LABELS",
    "LAYOUTS",
    "NO_SECONDARY_ID",
    "OUTPUT_WARNING_LEVEL",
    "PINV_RELATIVE_THRESHOLD",
    "PWM_MAX_HZ",
    "REINIT_PARAMS",
    "AuxLike",
    "BatchOutput",
    "Board",
    "CommandRecord",
    "FlightController",
    "MixOutput",
    "Mixer",
    "MixerTable",
    "OffboardCommand",
    "OutputType",
    "ParamDiff",
    "RCFrame",
    "StateEstimate",
    "StepOutput",
    "board",
    "canned_id",
    "canned_mixer",
    "diff_params",
    "differences",
    "firmware_derived_matrix",
    "format_matrix",
    "format_value",
    "invert_mixer",
    "iter_case",
    "matrix_index",
    "max_thrust",
    "mode_params",
    "parse_override",
    "plan_load",
    "push_order",
    "rate_kind",
    "read_cases",
    "record_text",
    "result_head",
    "round_f32",
    "same_value",
    "secondary_valid",
    "selection_params",
    "verified_equal",
]


def __getattr__(name: str) -> object:
    """Import a public name on first use (PEP 562)."""
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'flightmix.firmware' has no attribute {name!r}")
    value = getattr(_importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
