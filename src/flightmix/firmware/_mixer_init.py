"""What ``Mixer::init_mixing`` reads from a parameter set: the tables it applies (canned or
custom), the kernel's configuration arrays, and what the header does silently that a user should
know (:class:`flightmix.firmware.Mixer` is built from these).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import ParamError
from flightmix.firmware import _kernel as k
from flightmix.firmware._canned import CUSTOM_MIXER_ID, FIXED_WING_IDS, canned_mixer
from flightmix.firmware._tables import MixerTable, OutputType
from flightmix.model import DEFAULT_AIR_DENSITY, MIN_MOTOR_KV, RotorModel
from flightmix.params import (
    N_INPUTS,
    N_MIXER_OUTPUTS,
    ParamSet,
    mixer_param,
    output_type_param,
    pwm_rate_param,
)

__all__ = [
    "DSHOT_MIN_RATE_HZ",
    "applied_table",
    "custom_matrix",
    "custom_table",
    "header_warnings",
    "kernel_config",
]


def custom_table(params: ParamSet, prefix: Literal["PRI", "SEC"] = "PRI") -> MixerTable:
    """The custom mixer (id 11) stored in ``params``: the matrix ``PRI_MIXER_a_b`` (or
    ``SEC_MIXER_a_b``) and the header ``PRI_MIXER_OUT_i`` / ``PRI_MIXER_PWM_i``; absent entries
    take the firmware defaults. (The firmware has no secondary header: a custom secondary
    contributes only its matrix, and the header always comes from the primary.)"""
    matrix = custom_matrix(params, prefix)
    return MixerTable("custom", CUSTOM_MIXER_ID, *_custom_header(params), matrix)


def custom_matrix(params: ParamSet, prefix: Literal["PRI", "SEC"] = "PRI") -> NDArray[np.float32]:
    """The 10x10 matrix (input x output) stored in ``PRI_MIXER_a_b`` or ``SEC_MIXER_a_b``."""
    return np.array(
        [
            [params.float_value(mixer_param(prefix, a, b)) for b in range(N_MIXER_OUTPUTS)]
            for a in range(N_INPUTS)
        ],
        dtype=np.float32,
    )


def _custom_header(params: ParamSet) -> tuple[tuple[OutputType, ...], tuple[float, ...]]:
    types = []
    for i in range(N_MIXER_OUTPUTS):
        name = output_type_param(i)
        code = params.int_value(name)
        if not 0 <= code <= 3:
            raise ParamError(
                f"{params.where(name)}: expected an integer 0..3 "
                f"(0 AUX, 1 servo, 2 motor, 3 GPIO), got {code}"
            )
        types.append(OutputType(code))
    rates = tuple(params.float_value(pwm_rate_param(i)) for i in range(N_MIXER_OUTPUTS))
    return tuple(types), rates


def applied_table(
    params: ParamSet, mixer_id: int, prefix: Literal["PRI", "SEC"], *, as_secondary: bool
) -> MixerTable | None:
    if 0 <= mixer_id < CUSTOM_MIXER_ID:
        return canned_mixer(mixer_id, as_secondary=as_secondary)
    if mixer_id == CUSTOM_MIXER_ID and prefix == "SEC":
        # No secondary header on the board: the matrix only, under a neutral header.
        return MixerTable(
            "custom", CUSTOM_MIXER_ID, (OutputType.AUX,) * N_MIXER_OUTPUTS,
            (50.0,) * N_MIXER_OUTPUTS, custom_matrix(params, "SEC"),
        )  # fmt: skip
    if mixer_id == CUSTOM_MIXER_ID:
        return custom_table(params, prefix)
    return None


def kernel_config(
    params: ParamSet, *, enabled: bool, kq: float
) -> tuple[NDArray[np.int32], NDArray[np.float32]]:
    icfg = np.zeros(k.N_ICFG, dtype=np.int32)
    icfg[k.I_FIXED_WING] = params.int_value("FIXED_WING") != 0
    icfg[k.I_REV_AILERON] = params.int_value("REV_AILERON") != 0
    icfg[k.I_REV_ELEVATOR] = params.int_value("REV_ELEVATOR") != 0
    icfg[k.I_REV_RUDDER] = params.int_value("REV_RUDDER") != 0
    icfg[k.I_THROTTLE_AXIS] = max(-1, min(3, params.int_value("RC_F_AXIS")))
    icfg[k.I_SPIN_WHEN_ARMED] = params.int_value("ARM_SPIN_MOTORS") != 0
    icfg[k.I_USE_MOTOR_PARAM] = params.int_value("USE_MOTOR_PARAM") != 0
    icfg[k.I_MIXING_ENABLED] = enabled
    icfg[k.I_MOTOR_KQ_OK] = kq >= MIN_MOTOR_KV
    fcfg = np.zeros(k.N_FCFG, dtype=np.float32)
    fcfg[k.F_IDLE] = params.float_value("MOTOR_IDLE_THR")
    # The one motor model (flightmix.model._motor); the kernel multiplies in float32.
    c1, k0, kv = RotorModel.from_params(params, DEFAULT_AIR_DENSITY).firmware_constants()
    with np.errstate(over="ignore"):  # extreme motor parameters: float32 inf, as the board
        fcfg[k.F_MOTOR_C1] = c1
        fcfg[k.F_MOTOR_K0] = k0
        fcfg[k.F_MOTOR_KV] = kv
    return icfg, fcfg


def header_warnings(params: ParamSet, primary: MixerTable) -> list[str]:
    """What the firmware does silently with this header and mode that a user should know."""
    out = []
    for i, (t, rate) in enumerate(zip(primary.output_types, primary.pwm_rate_hz, strict=True)):
        if t in (OutputType.SERVO, OutputType.MOTOR) and rate == 0:
            out.append(
                f"{pwm_rate_param(i)} = 0 on a {t.label} output: the STM32 driver divides by zero"
            )
        elif t in (OutputType.SERVO, OutputType.MOTOR) and rate >= DSHOT_MIN_RATE_HZ:
            out.append(
                f"{pwm_rate_param(i)} = {rate:g} selects DShot: the board sends "
                "trunc(raw * 1999 + 48), not the pulse width shown"
            )
    fixed_wing_table = primary.id in FIXED_WING_IDS
    if params.int_value("FIXED_WING") != int(fixed_wing_table) and primary.id != CUSTOM_MIXER_ID:
        out.append(
            f"FIXED_WING = {params.int_value('FIXED_WING')} with the "
            f"{'fixed-wing' if fixed_wing_table else 'multirotor'} mixer {primary.name}: "
            f"the {'fixed-wing' if params.int_value('FIXED_WING') else 'multirotor'} path is used"
        )
    if primary.id == 0:
        out.append(
            "ESC calibration mixes +Fz to every output while RC throttle arrives as -Fz: "
            "the outputs stay at 0 or idle unless Fz is positive"
        )
    return out


#: PWM rates at or above this select DShot on the STM32 boards (Hz).
DSHOT_MIN_RATE_HZ = 150_000.0
