"""What goes into and comes out of the firmware-equivalent controller
(:class:`flightmix.firmware.FlightController`): the estimator state, RC frames,
offboard commands, command records, and what one step produced.

Roll and pitch of a quaternion are derived as the estimator derives them in float, through the C
library's ``atan2f`` and ``asinf`` when it can be loaded.
"""

from __future__ import annotations

import ctypes
import ctypes.util
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from flightmix.firmware._command_manager import N_CHANNELS
from flightmix.firmware._controller import f32
from flightmix.firmware._f32 import round_f32_list

__all__ = [
    "CommandRecord",
    "OffboardCommand",
    "RCFrame",
    "StateEstimate",
    "StepOutput",
]


# -- inputs ---------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class StateEstimate:
    """The estimator state the controller reads: Euler angles (rad) and body rates (rad/s).

    Body frame NED (x forward, y right, z down). ``yaw`` is carried for completeness; the
    controller does not use it.
    """

    roll: float = 0.0
    pitch: float = 0.0
    p: float = 0.0
    q: float = 0.0
    r: float = 0.0
    yaw: float = 0.0

    @classmethod
    def from_quaternion(
        cls, w: float, x: float, y: float, z: float, p: float, q: float, r: float
    ) -> StateEstimate:
        """Roll and pitch from an attitude quaternion (w, x, y, z), as the estimator derives them
        in float (C ``atan2f``/``asinf``, §7.4); rates in rad/s."""
        w, x, y, z = f32(w), f32(x), f32(y), f32(z)
        roll_num = f32(2.0 * f32(f32(w * x) + f32(y * z)))
        roll_den = f32(1.0 - f32(2.0 * f32(f32(x * x) + f32(y * y))))
        sin_pitch = f32(2.0 * f32(f32(w * y) - f32(z * x)))
        yaw_num = f32(2.0 * f32(f32(w * z) + f32(x * y)))
        yaw_den = f32(1.0 - f32(2.0 * f32(f32(y * y) + f32(z * z))))
        return cls(
            roll=_atan2f(roll_num, roll_den),
            pitch=_asinf(sin_pitch),
            p=p,
            q=q,
            r=r,
            yaw=_atan2f(yaw_num, yaw_den),
        )


@dataclass(frozen=True, slots=True)
class RCFrame:
    """One received RC frame.

    Give either ``pulses_us`` (integer pulse widths, us, channels 0.., at most 24) or
    ``normalised`` (channel values, 0 at 1000 us and 1 at 2000 us); channels beyond the given
    ones keep their previous value. ``lost`` / ``failsafe``: the receiver reports a lost frame or
    its own failsafe.
    """

    pulses_us: tuple[int, ...] | None = None
    normalised: tuple[float, ...] | None = None
    lost: bool = False
    failsafe: bool = False

    @classmethod
    def centred(cls, throttle_us: int = 1000, *, channels: int = 8) -> RCFrame:
        """Sticks centred (1500 us), throttle at ``throttle_us`` on channel 2, switches off."""
        pulses = [1500] * channels
        pulses[2] = throttle_us
        for ch in range(4, channels):
            pulses[ch] = 1000
        return cls(pulses_us=tuple(pulses))

    def channel_values(self) -> list[float]:
        """The frame's normalised channel values, float32 (§4.1)."""
        if self.pulses_us is not None:
            return round_f32_list([(float(us) - 1000.0) / 1000.0 for us in self.pulses_us])
        if self.normalised is not None:
            return round_f32_list([float(n) for n in self.normalised])
        return []


@dataclass(frozen=True, slots=True)
class OffboardCommand:
    """One OFFBOARD_CONTROL message from the companion computer (§5.3).

    ``mode``: 0 pass-through; 1 roll-rate, pitch-rate, yaw-rate, throttle; 2 roll, pitch,
    yaw-rate, throttle (other modes are discarded, as the firmware does). ``u``: 10 values
    (Fx, Fy, Fz, Qx, Qy, Qz, u6..u9: throttle fractions, rad, rad/s or pass-through values);
    fewer are padded with 0. ``valid``: per channel; an invalid channel is inactive.
    """

    mode: int
    u: tuple[float, ...]
    valid: tuple[bool, ...] = (True,) * N_CHANNELS


@dataclass(frozen=True, slots=True)
class CommandRecord:
    """A command record: per channel (0 Fx .. 5 Qz, 6..9 aux) active flag, type and value.

    Types: 0 RATE (rad/s), 1 ANGLE (rad), 2 THROTTLE (fraction), 3 PASSTHROUGH.
    """

    active: tuple[bool, ...]
    types: tuple[int, ...]
    values: tuple[float, ...]


# -- outputs --------------------------------------------------------------------------------------
class StepOutput(NamedTuple):
    """What one :meth:`FlightController.step` produced.

    Attributes
    ----------
    ran
        A control cycle ran in this step.
    dt
        The cycle's dt (s), or None when none ran.
    u
        Controller output u[0..9] (float32 values as Python floats; held when no cycle ran).
    override
        The RC override bitfield the mixer selects its rows with.
    armed, failsafe
        State-machine flags after the step.
    errors
        Error bits after the step (0x80 invalid failsafe throttle, 0x10 time going backwards).
    rc_events
        Events of the RC frame of this step ("RC_FOUND", "RC_LOST", "REQUEST_ARM",
        "REQUEST_DISARM").
    """

    ran: bool
    dt: float | None
    u: tuple[float, ...]
    override: int
    armed: bool
    failsafe: bool
    errors: int
    rc_events: tuple[str, ...]


def _load_libm() -> Any:
    name = ctypes.util.find_library("m")
    try:
        lib = ctypes.CDLL(name)
        lib.atan2f.restype = ctypes.c_float
        lib.atan2f.argtypes = (ctypes.c_float, ctypes.c_float)
        lib.asinf.restype = ctypes.c_float
        lib.asinf.argtypes = (ctypes.c_float,)
    except (OSError, AttributeError, TypeError):  # pragma: no cover - no C library
        return None
    return lib


_LIBM = _load_libm()


def _atan2f(y: float, x: float) -> float:
    if _LIBM is not None:
        return float(_LIBM.atan2f(y, x))
    return float(np.arctan2(np.float32(y), np.float32(x)))  # pragma: no cover


def _asinf(x: float) -> float:
    if _LIBM is not None:
        return float(_LIBM.asinf(x))
    with np.errstate(invalid="ignore"):  # pragma: no cover
        return float(np.arcsin(np.float32(x)))
