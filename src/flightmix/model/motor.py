"""THE motor and rotor model: voltage -> rotor speed -> thrust and torque, and its inverse.

One steady-state model for every use in flightmix (``docs/firmware/mixer.md``
sections 4, 5 and 10): the design's full scale ``Omega_max^2``, the check's maximum thrust and
hover, the authority analysis (raw throttle back to rotor speed), and the constants the
firmware-equivalent kernel computes with (:meth:`RotorModel.firmware_constants`).

The motor equation, with ``K_Q = K_V`` as in the firmware::

    V = a Omega^2 + b Omega + c,   a = rho C1,   C1 = D^5 C_Q R / (4 pi^2 K_V),
                                   b = K_V (V s/rad),   c = R i0 (V)

thrust ``T = kT Omega^2`` with ``kT = C_T rho D^4 / (4 pi^2)`` (N s^2/rad^2) and drag torque
``Q = kQ Omega^2`` with ``kQ = C_Q rho D^5 / (4 pi^2)`` (N m s^2/rad^2). The firmware inverts it
the other way: a mixer output ``Omega^2`` becomes the throttle ``V / battery_v``.

>>> m = RotorModel(0.12, 0.0104, 0.5, 0.254, 0.11, 0.0072)
>>> round(m.omega(16.8), 2), round(m.voltage(m.omega(16.8)), 12)
(1219.74, 16.8)
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from flightmix.model.constants import DEFAULT_AIR_DENSITY

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.model.airframe import Motor, Propeller

#: The firmware treats the motor model as off when MOTOR_KV is below this (section 4).
MIN_MOTOR_KV = 1e-7

_FOUR_PI2 = 4.0 * math.pi**2


def thrust_gain(ct: float, rho: float, diameter_m: float) -> float:
    """Thrust per Omega^2, N s^2/rad^2: ``ct rho D^4 / (4 pi^2)``."""
    return ct * rho * diameter_m**4 / _FOUR_PI2


def torque_gain(cq: float, rho: float, diameter_m: float) -> float:
    """Drag torque per Omega^2, N m s^2/rad^2: ``cq rho D^5 / (4 pi^2)``."""
    return cq * rho * diameter_m**5 / _FOUR_PI2


def drag_coefficient(resistance_ohm: float, kv: float, diameter_m: float, cq: float) -> float:
    """``C1 = D^5 C_Q R / (4 pi^2 K_V)``, V s^2/rad^2 per kg/m^3, in the firmware's order of
    operations (0 when ``kv`` is below :data:`MIN_MOTOR_KV`: the firmware then outputs 0)."""
    if kv < MIN_MOTOR_KV:
        return 0.0
    return diameter_m**5 * cq * resistance_ohm / (_FOUR_PI2 * kv)


@dataclass(frozen=True)
class RotorModel:
    """One motor driving one propeller in air of density ``rho`` (kg/m^3).

    Attributes
    ----------
    resistance_ohm, kv_v_s_per_rad, no_load_current_a
        The motor (MOTOR_RESISTANCE, MOTOR_KV in V s/rad, NO_LOAD_CURRENT).
    diameter_m, ct, cq
        The propeller (PROP_DIAMETER, PROP_CT, PROP_CQ).
    rho
        Air density, kg/m^3.
    """

    resistance_ohm: float
    kv_v_s_per_rad: float
    no_load_current_a: float
    diameter_m: float
    ct: float
    cq: float
    rho: float = DEFAULT_AIR_DENSITY

    # -- construction ---------------------------------------------------------------------------
    @classmethod
    def of(cls, propeller: Propeller, motor: Motor, rho: float) -> RotorModel:
        """The model of an airframe's propeller and motor."""
        return cls(
            motor.resistance_ohm,
            motor.kv_v_s_per_rad,
            motor.no_load_current_a,
            propeller.diameter_m,
            propeller.ct,
            propeller.cq,
            rho,
        )

    @classmethod
    def from_values(cls, value: Callable[[str], float], rho: float) -> RotorModel:
        """The firmware's model from its parameters: ``value(name)`` gives MOTOR_RESISTANCE,
        MOTOR_KV, NO_LOAD_CURRENT, PROP_DIAMETER, PROP_CT, PROP_CQ (e.g.
        ``ParamSet.float_value``)."""
        return cls(
            value("MOTOR_RESISTANCE"),
            value("MOTOR_KV"),
            value("NO_LOAD_CURRENT"),
            value("PROP_DIAMETER"),
            value("PROP_CT"),
            value("PROP_CQ"),
            rho,
        )

    # -- coefficients ---------------------------------------------------------------------------
    @property
    def physical(self) -> bool:
        """False when the constants give no motor speed (K_V or D not positive, C_Q or R
        negative)."""
        return (
            self.kv_v_s_per_rad > 0
            and self.diameter_m > 0
            and self.cq >= 0
            and self.resistance_ohm >= 0
        )

    def coefficients(self) -> tuple[float, float, float]:
        """``(a, b, c)`` of ``V = a Omega^2 + b Omega + c`` (V s^2/rad^2, V s/rad, V)."""
        c1 = drag_coefficient(self.resistance_ohm, self.kv_v_s_per_rad, self.diameter_m, self.cq)
        return self.rho * c1, self.kv_v_s_per_rad, self.resistance_ohm * self.no_load_current_a

    def firmware_constants(self) -> tuple[float, float, float]:
        """``(C1, R i0, K_V)``: what the firmware-equivalent kernel multiplies with in float32
        (``V = rho C1 Omega^2 + R i0 + K_V Omega``), before rounding to float32."""
        c1 = drag_coefficient(self.resistance_ohm, self.kv_v_s_per_rad, self.diameter_m, self.cq)
        return c1, self.resistance_ohm * self.no_load_current_a, self.kv_v_s_per_rad

    @property
    def thrust_gain(self) -> float:
        """kT, N s^2/rad^2."""
        return thrust_gain(self.ct, self.rho, self.diameter_m)

    @property
    def torque_gain(self) -> float:
        """kQ, N m s^2/rad^2."""
        return torque_gain(self.cq, self.rho, self.diameter_m)

    # -- the model ------------------------------------------------------------------------------
    def voltage(self, omega: float) -> float:
        """Motor input voltage (V) that holds the rotor at ``omega`` (rad/s)."""
        a, b, c = self.coefficients()
        return a * omega * omega + b * omega + c

    def omega(self, volts: float) -> float:
        """Steady rotor speed (rad/s) at input voltage ``volts``; 0 at or below ``R i0``."""
        a, b, c = self.coefficients()
        if volts <= c:
            return 0.0
        if a == 0.0:
            return (volts - c) / b if b > 0 else 0.0
        return (-b + math.sqrt(b * b + 4.0 * a * (volts - c))) / (2.0 * a)

    def thrust(self, omega: float) -> float:
        """Thrust (N) at ``omega`` (rad/s)."""
        return self.thrust_gain * omega * omega

    def max_thrust(self, volts: float) -> float:
        """Thrust (N) at full voltage ``volts``: ``kT Omega_max^2``."""
        return self.thrust(self.omega(volts))


@dataclass(frozen=True, eq=False)
class MotorModel:
    """Several rotors' models run backwards: raw throttle -> rotor speed squared.

    ``V = raw * battery_v = a w^2 + b w + c``, one entry of ``a``, ``b``, ``c`` per motor (see
    :meth:`RotorModel.coefficients`).
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c: NDArray[np.float64]
    battery_v: float

    @classmethod
    def of(cls, rotors: Sequence[RotorModel], battery_v: float) -> MotorModel:
        """The bank of ``rotors`` at battery voltage ``battery_v``."""
        coeffs = np.array([r.coefficients() for r in rotors], dtype=np.float64).reshape(-1, 3)
        return cls(coeffs[:, 0], coeffs[:, 1], coeffs[:, 2], battery_v)

    def omega_squared(self, raw: NDArray[np.floating]) -> NDArray[np.float64]:
        """Rotor speed squared (rad^2/s^2) for raw outputs ``raw`` (..., n_motors)."""
        v = np.asarray(raw, dtype=np.float64) * self.battery_v - self.c
        v = np.maximum(v, 0.0)
        a = np.where(self.a > 0, self.a, 1.0)
        w = np.where(
            self.a > 0,
            (-self.b + np.sqrt(self.b**2 + 4.0 * a * v)) / (2.0 * a),
            v / np.where(self.b > 0, self.b, 1.0),
        )
        out: NDArray[np.float64] = w**2
        return out
