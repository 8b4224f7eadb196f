"""The physical vehicle the simulator flies, built from an airframe (pure, no I/O).

A :class:`Vehicle` holds the arrays :mod:`flightmix.sim.physics` integrates: one row per rotor
(position, thrust axis, spin, thrust and torque gains, the coefficients of the one motor
equation from :func:`flightmix.design.maths.motor_coefficients`, winding resistance, time
constant, output channel), one row per servo surface, the mass and the inertia tensor.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from flightmix.design import Airframe
from flightmix.design.maths import GRAVITY, motor_coefficients
from flightmix.errors import SimError
from flightmix.model.airframe import AERO_COEFFICIENTS, Propeller
from flightmix.sim import physics as ph


@dataclass(frozen=True, eq=False)
class Vehicle:
    """Arrays for the physics kernel.

    Attributes
    ----------
    name
        The airframe's name.
    rotors : float64 (n, physics.N_ROTOR_COLS)
        One row per rotor, columns ``physics.R_*``.
    surfaces : float64 (m, physics.N_SURF_COLS)
        One row per servo surface, columns ``physics.S_*``.
    mass_kg, inertia_kg_m2 (3, 3), battery_v, battery_resistance_ohm, drag_area_m2, rho,
    servo_time_constant_s, servo_rate_per_s
        As in the airframe (``rho`` is the air the vehicle flies in).
    rotor_labels, surface_labels
        Names for reports.
    aero : float64 (4 + physics.N_AERO_COEF,) or None
        Wing area (m^2), span (m), chord (m), ``pi e AR``, then the coefficients of
        :data:`flightmix.model.airframe.AERO_COEFFICIENTS`; ``None``: no aerodynamics.
    gravity_m_s2, induced_drag_s_per_m, ground_effect_n
        As in the airframe: gravity (m/s^2), rotor induced drag (N per N of thrust per m/s),
        ground-effect polynomial ``g0..g4`` (N; zeros: none). The coefficient floor is in the
        rotor table (``physics.R_KT_FLOOR``, ``R_KQ_FLOOR``).
    """

    name: str
    rotors: NDArray[np.float64]
    surfaces: NDArray[np.float64]
    mass_kg: float
    inertia_kg_m2: NDArray[np.float64]
    battery_v: float
    battery_resistance_ohm: float
    drag_area_m2: float
    rho: float
    servo_time_constant_s: float
    servo_rate_per_s: float
    rotor_labels: tuple[str, ...]
    surface_labels: tuple[str, ...]
    aero: NDArray[np.float64] | None = None
    gravity_m_s2: float = GRAVITY
    induced_drag_s_per_m: float = 0.0
    ground_effect_n: tuple[float, float, float, float, float] = (0.0, 0.0, 0.0, 0.0, 0.0)

    @property
    def n_rotors(self) -> int:
        """Number of rotors."""
        return int(self.rotors.shape[0])

    @property
    def n_surfaces(self) -> int:
        """Number of servo surfaces."""
        return int(self.surfaces.shape[0])

    def params(self, wind_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> NDArray[np.float64]:
        """The kernel's parameter vector (``physics.P_*``)."""
        p = np.zeros(ph.N_PARAMS)
        p[ph.P_MASS] = self.mass_kg
        p[ph.P_G] = self.gravity_m_s2
        p[ph.P_CD_INDUCED] = self.induced_drag_s_per_m
        p[ph.P_GE : ph.P_GE + 5] = self.ground_effect_n
        p[ph.P_RHO] = self.rho
        p[ph.P_BATT_V] = self.battery_v
        p[ph.P_BATT_R] = self.battery_resistance_ohm
        p[ph.P_CDA] = self.drag_area_m2
        p[ph.P_SERVO_TAU] = self.servo_time_constant_s
        p[ph.P_SERVO_RATE] = self.servo_rate_per_s
        p[ph.P_WIND : ph.P_WIND + 3] = wind_ned
        poly = self.rotors[:, ph.R_KT1 : ph.R_C2 + 1]
        p[ph.P_POLY] = 1.0 if poly.size and bool(np.any(poly != 0.0)) else 0.0
        if self.aero is not None:
            p[ph.P_AERO] = 1.0
            p[ph.P_AERO_S : ph.P_AERO_COEF + ph.N_AERO_COEF] = self.aero
        return p

    def varied(
        self,
        *,
        mass_scale: float = 1.0,
        inertia_scale: float = 1.0,
        cg_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
        thrust_scale: NDArray[np.float64] | None = None,
    ) -> Vehicle:
        """A variant (Monte-Carlo): scaled mass and inertia, the CG moved by ``cg_offset_m``
        (rotor positions move the other way), per-rotor thrust gains scaled."""
        rot = self.rotors.copy()
        rot[:, ph.R_POS : ph.R_POS + 3] -= np.asarray(cg_offset_m)
        if thrust_scale is not None:
            for col in (ph.R_KT, ph.R_KT1, ph.R_KT2, ph.R_KT_FLOOR):
                rot[:, col] *= thrust_scale
        return replace(
            self,
            rotors=rot,
            mass_kg=self.mass_kg * mass_scale,
            inertia_kg_m2=self.inertia_kg_m2 * inertia_scale,
        )


def vehicle_from_airframe(airframe: Airframe, *, rho: float | None = None) -> Vehicle:
    """The physical vehicle of ``airframe`` (validated with :meth:`Airframe.checked`).

    Parameters
    ----------
    airframe
        Must give ``inertia_kg_m2``.
    rho
        Air density the vehicle flies in (kg/m^3); default the airframe's ``air_density``.

    Raises
    ------
    SimError
        The airframe has no ``inertia_kg_m2`` (one line naming the file and the field).
    """
    af = airframe.checked()
    if af.inertia_kg_m2 is None:
        where = af.where("inertia_kg_m2")
        raise SimError(
            f"{where}: missing: the simulator needs the inertia tensor (kg m^2), e.g. "
            "inertia_kg_m2: [0.015, 0.015, 0.028] (Jxx, Jyy, Jzz) in a flightmix airframe file "
            "(docs/airframe-format.md)"
        )
    air = af.air_density if rho is None else float(rho)
    rot = np.zeros((len(af.rotors), ph.N_ROTOR_COLS))
    for i, r in enumerate(af.rotors):
        prop = _sim_propeller(af.rotor_propeller(i))
        motor = af.rotor_motor(i)
        a, b, c = motor_coefficients(prop, motor, air)
        r_over_kv = motor.resistance_ohm / motor.kv_v_s_per_rad
        d = prop.diameter_m
        if prop.ct_poly is not None:
            rot[i, ph.R_KT1] = air * d**3 * prop.ct_poly[1] / (2.0 * math.pi)
            rot[i, ph.R_KT2] = air * d**2 * prop.ct_poly[2]
        if prop.cq_poly is not None:
            rot[i, ph.R_KQ1] = air * d**4 * prop.cq_poly[1] / (2.0 * math.pi)
            rot[i, ph.R_KQ2] = air * d**3 * prop.cq_poly[2]
            rot[i, ph.R_B1] = r_over_kv * rot[i, ph.R_KQ1]
            rot[i, ph.R_C2] = r_over_kv * rot[i, ph.R_KQ2]
        rot[i, ph.R_POS : ph.R_POS + 3] = r.position_m
        rot[i, ph.R_AXIS : ph.R_AXIS + 3] = r.axis
        rot[i, ph.R_SPIN] = r.spin_sign
        rot[i, ph.R_KT] = prop.thrust_gain(air)
        rot[i, ph.R_KQ] = prop.torque_gain(air)
        floor = af.propeller_coefficient_floor
        if floor > 0.0 and (prop.ct_poly is not None or prop.cq_poly is not None):
            rot[i, ph.R_KT_FLOOR] = floor * air * d**4 / (4.0 * math.pi**2)
            rot[i, ph.R_KQ_FLOOR] = floor * air * d**5 / (4.0 * math.pi**2)
        rot[i, ph.R_A] = a
        rot[i, ph.R_B] = b
        rot[i, ph.R_C] = c
        rot[i, ph.R_RES] = motor.resistance_ohm
        rot[i, ph.R_TAU] = af.motor_time_constant_s
        rot[i, ph.R_OUT] = r.output
    surf = np.zeros((len(af.surfaces), ph.N_SURF_COLS))
    controls = {c.surface: c.rad_per_unit for c in af.aero.controls} if af.aero else {}
    for j, s in enumerate(af.surfaces):
        surf[j, ph.S_OUT] = s.output
        if s.name in controls:  # acts through the aerodynamic coefficients only
            surf[j, ph.S_DEFL : ph.S_DEFL + 3] = controls[s.name]
        else:
            surf[j, ph.S_TORQUE : ph.S_TORQUE + 3] = s.torque_per_unit
            surf[j, ph.S_FORCE : ph.S_FORCE + 3] = s.force_per_unit
    aero = None
    if af.aero is not None:
        w = af.aero
        aspect = w.wing_span_m**2 / w.wing_area_m2
        aero = np.array(
            [w.wing_area_m2, w.wing_span_m, w.wing_chord_m, math.pi * w.oswald_efficiency * aspect]
            + [float(getattr(w, name)) for name in AERO_COEFFICIENTS]
        )
    return Vehicle(
        name=af.name,
        rotors=rot,
        surfaces=surf,
        mass_kg=af.mass_kg,
        inertia_kg_m2=np.array(af.inertia_kg_m2, dtype=np.float64),
        battery_v=af.battery_max_v,
        battery_resistance_ohm=af.battery_resistance_ohm,
        drag_area_m2=af.body_drag_area_m2,
        rho=air,
        servo_time_constant_s=af.servo_time_constant_s,
        servo_rate_per_s=af.servo_rate_per_s,
        rotor_labels=tuple(r.name or f"rotor{i}" for i, r in enumerate(af.rotors)),
        surface_labels=tuple(s.name for s in af.surfaces),
        aero=aero,
        gravity_m_s2=af.gravity_m_s2,
        induced_drag_s_per_m=af.induced_drag_s_per_m,
        ground_effect_n=af.ground_effect_n or (0.0, 0.0, 0.0, 0.0, 0.0),
    )


def _sim_propeller(prop: Propeller) -> Propeller:
    """``prop`` with the static terms of its advance-ratio polynomials (when given) as its
    ``ct`` and ``cq``: the propeller the simulator flies."""
    return replace(
        prop,
        ct=prop.ct if prop.ct_poly is None else prop.ct_poly[0],
        cq=prop.cq if prop.cq_poly is None else prop.cq_poly[0],
    )
