"""Saturation handling: what to do with mixer outputs that leave the actuators' range.

A :class:`Saturation` takes the mixer's 10 outputs per command (after the matrix product and
the motor model, before the output stage clamps them to ``[idle, 1]`` or ``[-1, 1]``) and
returns what goes to the output stage, with the divisor the firmware reports as
``max_output``. The firmware's own step is :data:`FIRMWARE_SCALING` (every motor multiplied by
``1 / max |motor|`` when that exceeds 1, in float32): it is the very function the compiled
mixing loop calls (:func:`flightmix.firmware._kernel.saturate_block`), so the
firmware-equivalent :class:`~flightmix.Mixer` stays exact and keeps its speed. Other strategies
(other allocation methods, priorities between axes) implement the same interface beside it.

>>> import numpy as np
>>> out = np.array([[1.6, 0.4, 0.8, 0.2, 0.9, 0, 0, 0, 0, 0]], dtype=np.float32)
>>> motors = np.array([True] * 4 + [False] * 6)
>>> scaled, peak = FIRMWARE_SCALING.saturate(out, motors)
>>> [round(float(x), 4) for x in scaled[0, :5]], peak.tolist()
([1.0, 0.25, 0.5, 0.125, 0.9], [1.600000023841858])
>>> NO_SATURATION.saturate(out, motors)[0][0, 0] == out[0, 0]
np.True_
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from flightmix.errors import MixerError
from flightmix.firmware import _kernel as k

__all__ = [
    "FIRMWARE_SCALING",
    "NO_SATURATION",
    "FirmwareScaling",
    "NoSaturation",
    "Saturation",
]


class Saturation(Protocol):
    """The saturation step of a mixer.

    ``saturate(outputs, motors, fixed_wing=False)`` takes ``outputs`` (N, 10) float32 (the
    mixer's outputs before the output stage) and ``motors`` (10,) bool (the motor outputs), and
    returns ``(outputs', max_output)``: (N, 10) float32 and (N,) float32. ``fixed_wing`` is the
    firmware's FIXED_WING path. It must not change its inputs.
    """

    @property
    def name(self) -> str:
        """A short name for reports (``firmware``)."""
        ...

    def saturate(
        self, outputs: NDArray[np.float32], motors: NDArray[np.bool_], fixed_wing: bool = False
    ) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """The outputs after saturation handling, and the divisor per row."""
        ...


def _checked(outputs: NDArray[np.float32], motors: NDArray[np.bool_]) -> NDArray[np.float32]:
    out = np.array(outputs, dtype=np.float32, order="C", copy=True)
    if out.ndim != 2 or out.shape[1] != 10 or np.shape(motors) != (10,):
        raise MixerError(
            f"saturation: expected outputs (N, 10) and motors (10,), got {out.shape} and "
            f"{np.shape(motors)}"
        )
    return out


@dataclass(frozen=True)
class FirmwareScaling:
    """The firmware's saturation: on the multirotor path, every motor output divided by the
    largest |motor output| when it exceeds 1 (servos untouched), in float32 as the board does."""

    name: str = "firmware"

    def saturate(
        self, outputs: NDArray[np.float32], motors: NDArray[np.bool_], fixed_wing: bool = False
    ) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """See :class:`Saturation`; bit for bit the step inside the compiled mixing loop."""
        out = _checked(outputs, motors)
        kinds = np.where(np.asarray(motors, dtype=bool), k.C_MIXER_MOTOR, k.C_MIXER_SERVO)
        peak = np.empty(out.shape[0], dtype=np.float32)
        k.saturate_rows_compiled(out, kinds.astype(np.int8), bool(fixed_wing), peak)
        return out, peak


@dataclass(frozen=True)
class NoSaturation:
    """No saturation handling: the outputs go to the output stage as they are (which clamps
    each one on its own, changing the wrench); the divisor is 1."""

    name: str = "none"

    def saturate(
        self, outputs: NDArray[np.float32], motors: NDArray[np.bool_], fixed_wing: bool = False
    ) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
        """See :class:`Saturation`."""
        out = _checked(outputs, motors)
        return out, np.ones(out.shape[0], dtype=np.float32)


#: The firmware's saturation scaling (what :class:`flightmix.Mixer` does).
FIRMWARE_SCALING = FirmwareScaling()
#: No saturation handling.
NO_SATURATION = NoSaturation()
