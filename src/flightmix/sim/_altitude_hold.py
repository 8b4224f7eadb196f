"""The companion computer's altitude hold in the simulator: it writes only the offboard throttle,
read off the vehicle's thrust table (vertical thrust against offboard throttle at level attitude,
steady rotors, through the board's own mixer)."""

from __future__ import annotations

import bisect
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from flightmix.design import GRAVITY
from flightmix.firmware import Mixer
from flightmix.model import Vehicle
from flightmix.model import _actuator_tables as tb
from flightmix.sim import _physics as ph
from flightmix.sim._board import BoardController
from flightmix.sim._vehicle import battery_volts

__all__ = ["AltitudeHold", "thrust_table"]


@dataclass
class AltitudeHold:
    """Stands in for the companion computer: writes only the offboard throttle."""

    thrust_n: NDArray[np.float64]
    throttle: NDArray[np.float64]
    mass_kg: float
    target_m: float | None = None
    gravity_m_s2: float = GRAVITY
    integral: float = 0.0

    def throttle_for(self, x: NDArray[np.float64], dt: float, airborne: bool) -> float:
        if self.target_m is None:
            return 0.0
        h = -float(x[2])
        v_up = -float(x[5])
        err = self.target_m - h
        v_sp = min(max(1.2 * err, -1.0), 1.5)
        if airborne:
            self.integral = min(max(self.integral + 2.0 * (v_sp - v_up) * dt, -3.0), 3.0)
        acc = 3.0 * (v_sp - v_up) + self.integral
        g = self.gravity_m_s2
        acc = min(max(acc, -0.6 * g), 0.6 * g)
        tilt_cos = max(1.0 - 2.0 * (float(x[7]) ** 2 + float(x[8]) ** 2), 0.5)
        want = self.mass_kg * (g + acc) / tilt_cos
        thrust = self.thrust_list
        i = bisect.bisect_left(thrust, want)
        if i <= 0:
            return self.throttle_list[0]
        if i >= len(thrust):
            return self.throttle_list[-1]
        f = (want - thrust[i - 1]) / (thrust[i] - thrust[i - 1])
        return self.throttle_list[i - 1] + f * (self.throttle_list[i] - self.throttle_list[i - 1])

    def __post_init__(self) -> None:
        self.thrust_list = [float(v) for v in self.thrust_n]
        self.throttle_list = [float(v) for v in self.throttle]


def thrust_table(
    mixer: Mixer,
    board: BoardController,
    values: Mapping[str, float],
    vehicle: Vehicle,
    battery_v: float | None = None,
    rho: float | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Vertical thrust (N) at level attitude for offboard throttle 0..1 (steady rotors), the
    mixer told ``battery_v`` (default the vehicle's) and ``rho`` (default the mixer's)."""
    volts = battery_volts(vehicle)
    sensed_v = volts if battery_v is None else battery_v
    scale = values.get("RC_MAX_THR", 0.7)
    if values.get("USE_MOTOR_PARAM", 0):
        scale *= board.max_thrust
    throttle = np.linspace(0.0, 1.0, 101)
    thrust = np.zeros_like(throttle)
    for i, thr in enumerate(throttle):
        wrench = [0.0, 0.0, -thr * scale, 0.0, 0.0, 0.0]
        if rho is None:
            out = mixer.mix(wrench, battery_voltage=sensed_v)
        else:
            out = mixer.mix(wrench, battery_voltage=sensed_v, rho=rho)
        total = 0.0
        for j in range(vehicle.n_rotors):
            c = float(min(max(out.raw[int(vehicle.rotors[j, tb.R_OUT])], 0.0), 1.0))
            w = ph.steady_omega(vehicle.rotors, j, c * volts)
            total += vehicle.rotors[j, tb.R_KT] * w * w * -vehicle.rotors[j, tb.R_AXIS + 2]
        thrust[i] = total
    if not np.all(np.isfinite(thrust)):
        thrust = np.nan_to_num(thrust)
    thrust = np.maximum.accumulate(thrust)
    keep = np.concatenate([[True], np.diff(thrust) > 0])
    return thrust[keep], throttle[keep]
