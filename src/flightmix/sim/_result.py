"""What a simulation gives back: the sensor model the controller sees through and the simulated
flight (:class:`SimResult`, the trace, the verdict and the metrics)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from flightmix.sim._allocation import FIRMWARE
from flightmix.sim._verdict import Criterion

__all__ = ["SensorModel", "SimResult"]


@dataclass(frozen=True)
class SensorModel:
    """What the controller sees instead of the truth: gyro white noise (rad/s, standard
    deviation per sample), a constant gyro bias (rad/s, body p, q, r), and a delay of whole
    control cycles on the whole estimate. Default: the truth."""

    gyro_noise_rad_s: float = 0.0
    gyro_bias_rad_s: tuple[float, float, float] = (0.0, 0.0, 0.0)
    delay_cycles: int = 0
    seed: int = 0


@dataclass(frozen=True, eq=False)
class SimResult:
    """A simulated flight: one row per control cycle (the state the controller saw, the
    controller output ``u`` and the 14 raw mixer outputs it produced), the verdict, metrics.

    Attributes
    ----------
    t_s (N,), position_m (N, 3) NED, velocity_m_s (N, 3) NED, quaternion (N, 4) w x y z,
    euler_rad (N, 3) roll pitch yaw, rates_rad_s (N, 3) p q r, u (N, 10), raw (N, 14),
    omega_rad_s (N, n_rotors), setpoint (N, 3) roll (rad), pitch (rad), yaw rate (rad/s)
    commanded by offboard (NaN where not), armed (N,) bool
        The trace.
    verdict
        One of :data:`flightmix.sim._verdict.VERDICTS`: ``flew``, ``did-not-take-off``,
        ``lost-control``, ``crashed`` or ``not-applicable``.
    reason
        Why it did not fly, on one line (``None`` when it flew).
    crash_t_s
        When it crashed (``None`` otherwise).
    criteria
        Every criterion measured (:class:`flightmix.sim._verdict.Criterion`).
    airframe
        The airframe's name.
    checked
        False when it was flown without the preflight check (``flightmix sim --no-check``).
    t_end_s
        Time at the end of the simulation.
    final
        Final position, velocity, Euler angles and rates (lists).
    metrics
        See :func:`flightmix.sim._metrics.flight_metrics`.
    events
        ``(t_s, label)`` of the scenario's events that happened.
    warnings
        Remarks (the board refused to arm, the mixer drives an output the airframe does not
        have, hover physics only for a fixed wing, ...).
    allocator
        The allocation strategy that drove the motors (``firmware``: the board's own mix).
    """

    scenario: str
    rate_hz: float
    t_s: NDArray[np.float64]
    position_m: NDArray[np.float64]
    velocity_m_s: NDArray[np.float64]
    quaternion: NDArray[np.float64]
    euler_rad: NDArray[np.float64]
    rates_rad_s: NDArray[np.float64]
    u: NDArray[np.float64]
    raw: NDArray[np.float64]
    omega_rad_s: NDArray[np.float64]
    setpoint: NDArray[np.float64]
    armed: NDArray[np.bool_]
    motor_outputs: tuple[int, ...]
    motor_floor: float
    rotor_labels: tuple[str, ...]
    verdict: str
    reason: str | None
    crash_t_s: float | None
    t_end_s: float
    final: Mapping[str, list[float]]
    metrics: Mapping[str, Any]
    events: tuple[tuple[float, str], ...]
    warnings: tuple[str, ...]
    allocator: str = FIRMWARE
    criteria: tuple[Criterion, ...] = ()
    airframe: str = ""
    checked: bool = True

    @property
    def flew(self) -> bool:
        """True when the verdict is ``flew``."""
        return self.verdict == "flew"

    def to_json(self) -> dict[str, Any]:
        """The stable JSON form (``flightmix sim --json``)."""
        return {
            "scenario": self.scenario,
            "airframe": self.airframe,
            "verdict": self.verdict,
            "checked": self.checked,
            "allocator": self.allocator,
            "reason": self.reason,
            "criteria": [c.to_json() for c in self.criteria],
            "t_end_s": self.t_end_s,
            "crash_t_s": self.crash_t_s,
            "final": dict(self.final),
            "metrics": dict(self.metrics),
            "warnings": list(self.warnings),
        }
