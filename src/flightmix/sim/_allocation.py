"""Fly with another allocation strategy: ``simulate(..., allocator=NAME)``.

``firmware`` (the default) is the board's own mix, the compiled firmware loop, untouched. Any
other name (:data:`flightmix.alloc.STRATEGY_NAMES`) drives the motors instead:

- The strategy is built from the *intact* vehicle the mixer was made for
  (:func:`flightmix.analysis.multirotor_of_mixer`, from the run's own firmware
  mixer, not built again): the effectiveness of the motor
  columns and their bounds in the mixer's own units (raw throttle ``[idle, 1]`` for a
  normalised mixer; for ``USE_MOTOR_PARAM = 1`` rotor speed squared between idle and full
  throttle through the board's motor model at BATT_VOLT_MAX and the air density the sim's mixer
  uses).
- Each control cycle the controller's wrench command ``u`` (its ``Fz, Qx, Qy, Qz`` in the
  mixer's units: normalised, or N and N m) is allocated; the commands become the motors' raw
  outputs: throttle as they are, rotor speed squared through the firmware's motor model
  (``V = rho C1 w2 + R i0 + K_V sqrt(w2)``, divided by the sensed battery voltage, float32 as
  the board). Then the firmware's output stage: 0 when disarmed, at most 1, at least
  MOTOR_IDLE_THR with ARM_SPIN_MOTORS. Servos and aux outputs stay the firmware's.
- The firmware mix's quirks are not applied to the other strategies (the yaw cut below idle
  throttle, the secondary mixer of offboard commands: every command is allocated on the
  primary mixer's vehicle).
- After a motor failure (a ``motor`` event with thrust 0) only ``px4`` and ``optimal`` are
  told, as in the authority analysis (:data:`flightmix.analysis.TOLD_OF_FAILURES`):
  they are rebuilt at once with that motor's column removed (an ideal failure detector, no
  delay) and command it 0; ``ardupilot`` and ``betaflight`` keep the intact vehicle's mix. A
  partial loss (0 < thrust < 1) is told to nobody; restoring the thrust un-tells it.

Limitation: the bounds in rotor speed squared are those at BATT_VOLT_MAX; when the battery sags
the top of the range is lower than the strategy assumes and the output clamp at 1 applies.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from flightmix.alloc import STRATEGY_NAMES, Allocator
from flightmix.errors import AuthorityError, SimError
from flightmix.firmware import Mixer
from flightmix.firmware import _kernel as fk

#: The names ``simulate(allocator=...)`` and ``flightmix sim --allocator`` take.
ALLOCATOR_NAMES: tuple[str, ...] = STRATEGY_NAMES
#: The default: the firmware's own mix, bit for bit.
FIRMWARE = "firmware"


def check_allocator_name(name: object) -> str:
    """``name`` when it is a strategy name, else a :class:`~flightmix.errors.SimError`."""
    if not isinstance(name, str) or name not in ALLOCATOR_NAMES:
        raise SimError(
            f"allocator: unknown allocation strategy {name!r} "
            f"(expected one of {', '.join(ALLOCATOR_NAMES)})"
        )
    return name


class MotorAllocator:
    """A strategy other than ``firmware`` driving the motor outputs (module docstring).

    Parameters
    ----------
    name
        A strategy name other than ``firmware``.
    mixer
        The firmware-equivalent mixer of the board's parameters (its primary mixer and, for a
        physical one, the motor model), as the simulation built it.
    rho
        Air density (kg/m^3) of the board's motor model (the one the sim's mixer uses).

    Raises
    ------
    SimError
        The mixer has no multirotor vehicle to allocate on (fixed wing, invalid mixer, ...).
    """

    def __init__(self, name: str, mixer: Mixer, rho: float) -> None:
        from flightmix.analysis import multirotor_of_mixer

        self.name = check_allocator_name(name)
        if name == FIRMWARE:
            raise SimError("allocator: firmware is the board's own mix, not a MotorAllocator")
        try:
            self.vehicle = multirotor_of_mixer(mixer, name="the mixer", rho=rho)
        except AuthorityError as exc:
            raise SimError(f"allocator {name}: {exc}") from None
        self.mixer = mixer
        self.channels = np.array(self.vehicle.motor_columns, dtype=np.int64)
        self.dead = np.zeros(len(self.vehicle.motor_columns), dtype=np.bool_)
        self._physical = self.vehicle.motor_model is not None
        self._rho = np.float32(rho)
        self._alloc = self._build()

    def _build(self) -> Allocator:
        from flightmix.analysis import allocator_for

        return allocator_for(self.name, self.vehicle, self.mixer, self.dead)

    @property
    def told(self) -> bool:
        """Whether this strategy is told of motor failures."""
        from flightmix.analysis import TOLD_OF_FAILURES

        return self.name in TOLD_OF_FAILURES

    def set_thrust(self, output: int, thrust: float) -> None:
        """A ``motor`` event: output ``output`` now gives ``thrust`` (0..1) of its thrust."""
        cols = list(self.vehicle.motor_columns)
        if output not in cols or not self.told:
            return
        dead = self.dead.copy()
        dead[cols.index(output)] = thrust == 0.0
        if not np.array_equal(dead, self.dead) and not dead.all():
            self.dead = dead
            self._alloc = self._build()

    def outputs(
        self,
        u: NDArray[np.float64],
        armed: bool,
        batt_sensed: float,
        icfg: NDArray[np.int32],
        fcfg: NDArray[np.float32],
    ) -> NDArray[np.float32]:
        """Raw motor outputs (float32, one per :attr:`channels`) for the controller output
        ``u`` (10,); ``icfg``/``fcfg`` are the firmware mixer's configuration (idle, spin,
        motor constants)."""
        n = self.channels.shape[0]
        if not armed:
            return np.zeros(n, dtype=np.float32)
        w = np.asarray(u[2:6], dtype=np.float64)
        if not np.all(np.isfinite(w)):
            return np.zeros(n, dtype=np.float32)
        cmd = self._alloc.allocate(w).commands
        if self._physical:
            w2 = np.maximum(cmd, 0.0).astype(np.float32)
            batt = np.float32(batt_sensed)
            if icfg[fk.I_MOTOR_KQ_OK] != 0 and batt >= np.float32(1e-4):
                volts = (
                    self._rho * fcfg[fk.F_MOTOR_C1] * w2
                    + fcfg[fk.F_MOTOR_K0]
                    + fcfg[fk.F_MOTOR_KV] * np.sqrt(w2)
                )
                raw = (volts / batt).astype(np.float32)
            else:
                raw = np.zeros(n, dtype=np.float32)
        else:
            raw = cmd.astype(np.float32)
        idle = np.float32(fcfg[fk.F_IDLE])
        raw = np.minimum(raw, np.float32(1.0))
        if icfg[fk.I_SPIN_WHEN_ARMED] != 0:
            raw = np.where(raw < idle, idle, raw)
        raw = np.maximum(raw, np.float32(0.0))
        raw[self.dead] = 0.0
        out: NDArray[np.float32] = raw.astype(np.float32)
        return out

    def secondary_differs(self, mats: NDArray[np.float32]) -> bool:
        """Whether the firmware would mix some commands with other motor rows than the primary
        mixer's (a distinct secondary mixer for offboard commands)."""
        cols = self.channels
        prim = mats[3][:, cols]
        return any(not np.array_equal(mats[w][:, cols], prim) for w in range(3))
