"""The airframe's parts as values: propellers, motors, rotors, control surfaces and the
fixed-wing aerodynamics (frozen dataclasses; validated with the airframe, see
:mod:`flightmix.model._airframe_checks`). The conventions (NED, spin seen from above, the drag
torque's sign) are those of :mod:`flightmix.model._airframe`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from flightmix.model import _motor as rotor_model
from flightmix.params import SCHEMA

__all__ = [
    "AERO_COEFFICIENTS",
    "Aero",
    "AeroControl",
    "Motor",
    "Propeller",
    "Rotor",
    "Spin",
    "Surface",
    "Vector",
]

Spin = Literal["CCW", "CW"]
Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Propeller:
    """A propeller: ``diameter_m`` (m) and the thrust and torque coefficients ``ct``, ``cq``
    (thrust = ct rho D^4 Omega^2 / (4 pi^2), torque = cq rho D^5 Omega^2 / (4 pi^2)).

    ``ct_poly`` and ``cq_poly`` (optional, simulation only): rosflight_sim's advance-ratio
    polynomials ``C_T(J) = ct_poly[0] + ct_poly[1] J + ct_poly[2] J^2`` (and ``C_Q`` alike),
    ``J = 2 pi V / (Omega D)`` with ``V`` the axial inflow speed (m/s). When given, the
    simulator uses them instead of ``ct``/``cq`` (which stay what the firmware's motor model and
    the mixer design use).
    """

    diameter_m: float
    ct: float
    cq: float
    ct_poly: Vector | None = None
    cq_poly: Vector | None = None

    @classmethod
    def firmware_default(cls) -> Propeller:
        """The firmware's default PROP_DIAMETER, PROP_CT, PROP_CQ."""
        return cls(
            float(SCHEMA["PROP_DIAMETER"].default),
            float(SCHEMA["PROP_CT"].default),
            float(SCHEMA["PROP_CQ"].default),
        )

    def thrust_gain(self, rho: float) -> float:
        """Thrust per Omega^2, N s^2/rad^2: ``ct rho D^4 / (4 pi^2)``."""
        return rotor_model.thrust_gain(self.ct, rho, self.diameter_m)

    def torque_gain(self, rho: float) -> float:
        """Drag torque per Omega^2, N m s^2/rad^2: ``cq rho D^5 / (4 pi^2)``."""
        return rotor_model.torque_gain(self.cq, rho, self.diameter_m)


@dataclass(frozen=True)
class Motor:
    """A brushless motor: winding ``resistance_ohm``, back-EMF constant ``kv_v_s_per_rad``
    (V s/rad, *not* rpm/V; rpm/V converts as ``60 / (2 pi kv_rpm_per_v)``), and the no-load
    current ``no_load_current_a`` (A)."""

    resistance_ohm: float
    kv_v_s_per_rad: float
    no_load_current_a: float

    @classmethod
    def firmware_default(cls) -> Motor:
        """The firmware's default MOTOR_RESISTANCE, MOTOR_KV, NO_LOAD_CURRENT."""
        return cls(
            float(SCHEMA["MOTOR_RESISTANCE"].default),
            float(SCHEMA["MOTOR_KV"].default),
            float(SCHEMA["NO_LOAD_CURRENT"].default),
        )

    @classmethod
    def from_rpm_per_volt(
        cls, resistance_ohm: float, kv_rpm_per_v: float, no_load_current_a: float
    ) -> Motor:
        """A motor from its rating as sold (``kv_rpm_per_v`` in rpm/V)."""
        return cls(resistance_ohm, cls.kv_from_rpm_per_volt(kv_rpm_per_v), no_load_current_a)

    @staticmethod
    def kv_from_rpm_per_volt(kv_rpm_per_v: float) -> float:
        """Convert a motor constant in rpm/V (as sold) to the firmware's V s/rad.

        >>> round(Motor.kv_from_rpm_per_volt(560.0), 6)
        0.017052
        """
        return 60.0 / (2.0 * math.pi * kv_rpm_per_v)


@dataclass(frozen=True)
class Rotor:
    """One rotor: position (m, from the CG, NED), unit thrust ``axis``, ``spin`` seen from
    above, the mixer ``output`` channel 0..9 it is wired to, its PWM rate (Hz), and optionally
    its own propeller and motor (else the airframe's) and a ``name`` for reports."""

    position_m: Vector
    axis: Vector
    spin: Spin
    output: int
    pwm_rate_hz: float = 490.0
    propeller: Propeller | None = None
    motor: Motor | None = None
    name: str | None = None

    @property
    def spin_sign(self) -> int:
        """+1 for CCW, -1 for CW (seen from above): the sign of the angular velocity on axis."""
        return 1 if self.spin == "CCW" else -1


@dataclass(frozen=True)
class Surface:
    """A servo-driven control surface (or any servo) on mixer ``output`` 0..9: the torque
    (N m) and force (N) on the vehicle per unit of servo command (+1 = full deflection)."""

    name: str
    output: int
    torque_per_unit: Vector = (0.0, 0.0, 0.0)
    force_per_unit: Vector = (0.0, 0.0, 0.0)
    pwm_rate_hz: float = 50.0


#: The aerodynamic coefficients of :class:`Aero` (dimensionless), rosflight_sim's names in the
#: comments (Beard & McLain chapter 4; rates non-dimensional with ``b/(2 V_a)`` or ``c/(2 V_a)``).
AERO_COEFFICIENTS: tuple[str, ...] = (
    "cl_0",  # C_L_O
    "cl_alpha",  # C_L_alpha
    "cl_q",  # C_L_q
    "cl_delta_e",  # C_L_delta_e
    "cd_p",  # C_D_p (parasitic drag)
    "cd_q",  # C_D_q
    "cd_delta_e",  # C_D_delta_e
    "cy_0",  # C_Y_O
    "cy_beta",  # C_Y_beta
    "cy_p",  # C_Y_p
    "cy_r",  # C_Y_r
    "cy_delta_a",  # C_Y_delta_a
    "cy_delta_r",  # C_Y_delta_r
    "cell_0",  # C_ell_O
    "cell_beta",  # C_ell_beta
    "cell_p",  # C_ell_p
    "cell_r",  # C_ell_r
    "cell_delta_a",  # C_ell_delta_a
    "cell_delta_r",  # C_ell_delta_r
    "cm_0",  # C_m_O
    "cm_alpha",  # C_m_alpha
    "cm_q",  # C_m_q
    "cm_delta_e",  # C_m_delta_e
    "cn_0",  # C_n_O
    "cn_beta",  # C_n_beta
    "cn_p",  # C_n_p
    "cn_r",  # C_n_r
    "cn_delta_a",  # C_n_delta_a
    "cn_delta_r",  # C_n_delta_r
)


@dataclass(frozen=True)
class AeroControl:
    """How one servo surface deflects the aerodynamic controls: ``rad_per_unit`` = the
    aileron, elevator and rudder deflections ``(delta_a, delta_e, delta_r)`` in rad per unit of
    servo command (+1 = full deflection), Beard & McLain signs (+delta_e trailing edge down,
    nose down). A V-tail ruddervator gives both delta_e and delta_r."""

    surface: str
    rad_per_unit: Vector


@dataclass(frozen=True)
class Aero:
    """Fixed-wing aerodynamics, rosflight_sim's coefficient model (Beard & McLain chapter 4):
    wing area ``wing_area_m2`` (S), span ``wing_span_m`` (b), mean chord ``wing_chord_m`` (c),
    Oswald efficiency (rosflight_sim: 0.9), the coefficients of :data:`AERO_COEFFICIENTS`
    (default 0), and the surfaces that are aerodynamic controls (``controls``; those act only
    through the coefficients, not through their ``torque_per_unit``).

    ``C_L = cl_0 + cl_alpha alpha`` (no stall), ``C_D = cd_p + C_L^2 / (pi e AR)``,
    ``AR = b^2 / S``; forces and moments as rosflight_sim section 3.6.
    """

    wing_area_m2: float
    wing_span_m: float
    wing_chord_m: float
    oswald_efficiency: float = 0.9
    cl_0: float = 0.0
    cl_alpha: float = 0.0
    cl_q: float = 0.0
    cl_delta_e: float = 0.0
    cd_p: float = 0.0
    cd_q: float = 0.0
    cd_delta_e: float = 0.0
    cy_0: float = 0.0
    cy_beta: float = 0.0
    cy_p: float = 0.0
    cy_r: float = 0.0
    cy_delta_a: float = 0.0
    cy_delta_r: float = 0.0
    cell_0: float = 0.0
    cell_beta: float = 0.0
    cell_p: float = 0.0
    cell_r: float = 0.0
    cell_delta_a: float = 0.0
    cell_delta_r: float = 0.0
    cm_0: float = 0.0
    cm_alpha: float = 0.0
    cm_q: float = 0.0
    cm_delta_e: float = 0.0
    cn_0: float = 0.0
    cn_beta: float = 0.0
    cn_p: float = 0.0
    cn_r: float = 0.0
    cn_delta_a: float = 0.0
    cn_delta_r: float = 0.0
    controls: tuple[AeroControl, ...] = ()
