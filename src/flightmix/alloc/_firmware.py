"""``firmware``: the ROSflight mixer exactly as the board runs it (the existing kernel).

The firmware applies a fixed matrix, divides every motor output by the largest one when that
exceeds 1, and clamps motors to ``[MOTOR_IDLE_THR, 1]`` (``ARM_SPIN_MOTORS = 1``) or ``[0, 1]``
(``docs/firmware/mixer.md`` section 4). This strategy runs
:class:`flightmix.firmware.Mixer` itself, so its commands are the board's raw outputs bit
for bit (:meth:`Mixer.mix` for one command, :meth:`Mixer.mix_batch` for many; both the same
compiled float32 loop).

Made from an effectiveness and bounds (:class:`FirmwareAllocator`), the mixer is the custom
mixer ``PRIMARY_MIXER = 11`` whose matrix is the range-weighted pseudo-inverse of the
effectiveness (what ``flightmix design --normalised`` writes), in throttle units: the bounds
must then be ``[idle, 1]`` for every actuator. :meth:`FirmwareAllocator.from_mixer` wraps any
firmware-equivalent mixer (a canned one, a parameter file, a physical design) with a map from
raw outputs to actuator values.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flightmix.alloc._base import Allocation, AllocationError, Allocator, pinv_mixer
from flightmix.firmware import Mixer, matrix_index
from flightmix.params import FLOAT32_MAX, N_OUTPUTS, ParamSet

Array = NDArray[np.float64]
#: Use the primary mixer's rows for every input (no offboard stream: the default).
PRIMARY = 0x3
#: The kernel's row selection for :data:`PRIMARY` (every row from the primary).
_PRIMARY_ROWS = matrix_index(PRIMARY)
#: The board has 10 mixer outputs.
MAX_OUTPUTS = 10


def custom_mixer_params(mixer: ArrayLike, idle: float, *, spin_when_armed: bool = True) -> ParamSet:
    """Parameters of a normalised custom mixer (``PRIMARY_MIXER = 11``) with ``mixer``
    (n, 6 or n, 4: actuator per input Fx..Qz, or Fz..Qz) on outputs 0..n-1 as motors.

    The board's matrix is input x output: ``PRI_MIXER_a_b = mixer[b, a]``.
    """
    m = np.asarray(mixer, dtype=np.float64)
    if m.shape[1] == 4:
        full = np.zeros((m.shape[0], 6))
        full[:, 2:6] = m
        m = full
    n = m.shape[0]
    if n > MAX_OUTPUTS:
        raise AllocationError(f"the board has {MAX_OUTPUTS} mixer outputs, not {n}")
    values: dict[str, object] = {
        "PRIMARY_MIXER": 11,
        "USE_MOTOR_PARAM": 0,
        "MOTOR_IDLE_THR": float(idle),
        "ARM_SPIN_MOTORS": 1 if spin_when_armed else 0,
    }
    for b in range(n):
        values[f"PRI_MIXER_OUT_{b}"] = 2
        values[f"PRI_MIXER_PWM_{b}"] = 490.0
        for a in range(6):
            values[f"PRI_MIXER_{a}_{b}"] = float(m[b, a])
    return ParamSet.defaults().updated(values)


class FirmwareAllocator(Allocator):
    """The firmware-equivalent mixer behind the :class:`Allocator` interface.

    Parameters
    ----------
    effectiveness, lower, upper
        As for every allocator. Without ``mixer``: ``upper`` must be 1 and ``lower`` one idle
        value in ``[0, 1)`` for every actuator (throttle units), and the board runs the
        range-weighted pseudo-inverse as a custom mixer.
    """

    name = "firmware"

    def __init__(self, effectiveness: ArrayLike, lower: ArrayLike, upper: ArrayLike) -> None:
        super().__init__(effectiveness, lower, upper)
        lo, hi = self.lower, self.upper
        if not (np.all(hi == 1.0) and np.all(lo == lo[0]) and 0.0 <= lo[0] < 1.0):
            raise AllocationError(
                "firmware: the board clamps motors to [MOTOR_IDLE_THR, 1]; give bounds [idle, 1] "
                "in throttle units, or wrap a physical mixer with FirmwareAllocator.from_mixer"
            )
        p = pinv_mixer(self._w, np.zeros_like(lo), np.ones_like(hi))
        params = custom_mixer_params(p, float(lo[0]), spin_when_armed=bool(lo[0] > 0))
        self._setup(Mixer(params), list(range(self.n_actuators)), None)

    def _setup(
        self,
        mixer: Mixer,
        columns: Sequence[int],
        to_actuator: Callable[[NDArray[np.floating]], Array] | None,
    ) -> None:
        if mixer.primary is None:
            raise AllocationError("firmware: the primary mixer is invalid (PRIMARY_MIXER)")
        self.mixer = mixer
        self._columns = list(columns)
        self._column_index = np.asarray(self._columns, dtype=np.intp)
        self._to_actuator = to_actuator
        # The command (1, 10) and raw output (1, 14) arrays allocate() reuses.
        self._u_one = np.zeros((1, 10))
        self._raw_one = np.empty((1, N_OUTPUTS), dtype=np.float32)

    @classmethod
    def from_mixer(
        cls,
        mixer: Mixer,
        effectiveness: ArrayLike,
        lower: ArrayLike,
        upper: ArrayLike,
        columns: Sequence[int],
        to_actuator: Callable[[NDArray[np.floating]], Array] | None = None,
    ) -> FirmwareAllocator:
        """Wrap an existing firmware-equivalent ``mixer``.

        ``columns`` are the board outputs of the effectiveness columns; ``to_actuator`` maps raw
        outputs (N, len(columns)) to actuator values (for a physical mixer: rotor speed squared,
        e.g. :meth:`flightmix.model._vehicle.Vehicle.actuator_values`); default: the raw values.
        """
        self = cls.__new__(cls)
        Allocator.__init__(self, effectiveness, lower, upper)
        self._setup(mixer, columns, to_actuator)
        return self

    def _command6(self, wanted4: Array) -> Array:
        cmd = np.zeros((wanted4.shape[0], 6))
        cmd[:, 2:6] = wanted4
        return cmd

    def _actuators(self, raw: NDArray[np.floating]) -> Array:
        vals = np.asarray(raw, dtype=np.float64)[:, self._columns]
        if self._to_actuator is not None:
            return self._to_actuator(vals)
        return vals

    def _commands(self, wanted4: Array) -> Array:
        raw = self.mixer.mix_batch(self._command6(wanted4), override=PRIMARY).raw
        return self._actuators(raw)

    def allocate(self, wanted: ArrayLike) -> Allocation:
        """One command through :meth:`Mixer.mix` (the single-command path of the kernel)."""
        w = np.asarray(wanted, dtype=np.float64).ravel()
        if w.shape[0] not in (4, self._b.shape[0]):
            raise AllocationError(f"wanted: expected {self._b.shape[0]} values, got {w.shape}")
        tail = w[-4:].tolist()
        if not all(abs(x) <= FLOAT32_MAX for x in tail):  # NaN, inf, past float32: mix() says so
            self.mixer.mix([0.0, 0.0, *tail], override=PRIMARY)
        self._u_one[0, 2:6] = tail
        self.mixer.raw_into(self._u_one, _PRIMARY_ROWS, self._raw_one)
        vals = self._raw_one[0, self._column_index].astype(np.float64)  # a copy: buffer reused
        if self._to_actuator is not None:
            vals = self._to_actuator(vals.reshape(1, -1))[0]
        return Allocation(vals, self._b @ vals)
