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

The one entry point from a parameter set is :meth:`RotorModel.from_params` (and back,
:meth:`RotorModel.to_params`); the one solver for the rotor speed is :func:`steady_speed`.

>>> m = RotorModel(0.12, 0.0104, 0.5, 0.254, 0.11, 0.0072)
>>> round(m.omega(16.8), 2), round(m.voltage(m.omega(16.8)), 12)
(1219.74, 16.8)
>>> RotorModel.from_params(m.to_params()) == m
True
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, overload, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from flightmix.model._constants import DEFAULT_AIR_DENSITY, MIN_MOTOR_KV

if TYPE_CHECKING:  # pragma: no cover
    from flightmix.model._airframe import Motor, Propeller

__all__ = [
    "ROTOR_PARAMS",
    "MotorModel",
    "RotorModel",
    "drag_coefficient",
    "steady_speed",
    "thrust_gain",
    "torque_gain",
]

#: The firmware parameters of the rotor model, in the order of :class:`RotorModel`'s fields.
ROTOR_PARAMS: tuple[str, ...] = (
    "MOTOR_RESISTANCE",
    "MOTOR_KV",
    "NO_LOAD_CURRENT",
    "PROP_DIAMETER",
    "PROP_CT",
    "PROP_CQ",
)

_FOUR_PI2 = 4.0 * math.pi**2


@runtime_checkable
class FloatParams(Protocol):
    """A parameter set that gives a parameter's value as a float (e.g.
    :class:`flightmix.params.ParamSet`)."""

    def float_value(self, name: str) -> float:
        """The value of parameter ``name`` (the set's, else the firmware default)."""
        ...


#: Where :meth:`RotorModel.from_params` reads the parameters: a parameter set, or values by
#: name (int or float).
ParamSource = FloatParams | Mapping[str, float]


@overload
def steady_speed(a: float, b: float, load_v: float) -> float: ...
@overload
def steady_speed(
    a: NDArray[np.float64], b: NDArray[np.float64], load_v: NDArray[np.float64]
) -> NDArray[np.float64]: ...
def steady_speed(
    a: float | NDArray[np.float64],
    b: float | NDArray[np.float64],
    load_v: float | NDArray[np.float64],
) -> float | NDArray[np.float64]:
    """The positive root ``Omega`` (rad/s) of ``a Omega^2 + b Omega = load_v``: the steady rotor
    speed of the motor equation (``load_v = V - c``, V), for floats or numpy arrays alike.

    The one solver for the rotor speed (the firmware-equivalent float32 controller and the
    compiled simulator keep their own arithmetic, see :mod:`flightmix.firmware._controller` and
    :mod:`flightmix.sim._physics`). ``a`` must not be 0 (the caller takes ``load_v / b``).

    >>> steady_speed(1.0, 2.0, 3.0)
    1.0
    """
    arrays = any(isinstance(x, np.ndarray) for x in (a, b, load_v))
    # Floats keep Python's float semantics (a negative discriminant raises ValueError).
    sqrt: Callable[[Any], Any] = np.sqrt if arrays else math.sqrt
    root: float | NDArray[np.float64] = (-b + sqrt(b * b + 4.0 * a * load_v)) / (2.0 * a)
    return root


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
    def from_params(cls, params: ParamSource, rho: float = DEFAULT_AIR_DENSITY) -> RotorModel:
        """The firmware's model from its parameters :data:`ROTOR_PARAMS` (MOTOR_RESISTANCE,
        MOTOR_KV, NO_LOAD_CURRENT, PROP_DIAMETER, PROP_CT, PROP_CQ) in air of density ``rho``
        (kg/m^3). ``params`` is a parameter set (``float_value``) or values by name."""
        if isinstance(params, FloatParams):  # a ParamSet is a Mapping too: its defaults count
            values = [params.float_value(name) for name in ROTOR_PARAMS]
        else:
            values = [float(params[name]) for name in ROTOR_PARAMS]
        resistance, kv, no_load, diameter, ct, cq = values
        return cls(resistance, kv, no_load, diameter, ct, cq, rho)

    def to_params(self) -> dict[str, float]:
        """The parameters :data:`ROTOR_PARAMS` that give this model (air density is none of
        them: the firmware's sensors hold it)."""
        return dict(
            zip(
                ROTOR_PARAMS,
                (
                    self.resistance_ohm,
                    self.kv_v_s_per_rad,
                    self.no_load_current_a,
                    self.diameter_m,
                    self.ct,
                    self.cq,
                ),
                strict=True,
            )
        )

    def parts(self) -> tuple[Propeller, Motor]:
        """The airframe's propeller and motor of this model (no polynomial coefficients)."""
        from flightmix.model._airframe import Motor, Propeller

        return (
            Propeller(self.diameter_m, self.ct, self.cq),
            Motor(self.resistance_ohm, self.kv_v_s_per_rad, self.no_load_current_a),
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
        return steady_speed(a, b, volts - c)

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
        w = np.where(self.a > 0, steady_speed(a, self.b, v), v / np.where(self.b > 0, self.b, 1.0))
        out: NDArray[np.float64] = w**2
        return out
