"""The column layout of a vehicle's rotor and surface tables (:class:`flightmix.model.Vehicle`),
as the physics kernel (:mod:`flightmix.sim._physics`) reads them: one row per rotor, one row per
servo surface, float64.
"""

from __future__ import annotations

# Columns of the rotor table (n, N_ROTOR_COLS).
R_POS = 0  # 0..2 position, m
R_AXIS = 3  # 3..5 unit thrust axis
R_SPIN = 6  # +1 CCW, -1 CW seen from above
R_KT = 7  # thrust per Omega^2, N s^2
R_KQ = 8  # drag torque per Omega^2, N m s^2
R_A = 9  # motor equation V = a W^2 + b W + c
R_B = 10
R_C = 11
R_RES = 12  # winding resistance, ohm
R_TAU = 13  # speed time constant, s (0: instant)
R_OUT = 14  # output channel
# Advance-ratio propeller (rosflight_sim section 2.2; zero for a constant C_T, C_Q):
# T = kT W^2 + kT1 V W + kT2 V^2, Q = kQ W^2 + kQ1 V W + kQ2 V^2 with V the axial inflow (m/s),
# and the motor equation's b and c grow by b1 V and c2 V^2.
R_KT1 = 15  # rho D^3 CT_1 / (2 pi)
R_KT2 = 16  # rho D^2 CT_2
R_KQ1 = 17  # rho D^4 CQ_1 / (2 pi)
R_KQ2 = 18  # rho D^3 CQ_2
R_B1 = 19  # (R / K_V) kQ1
R_C2 = 20  # (R / K_V) kQ2
# The floor of the advance-ratio coefficients (rosflight_sim: C_T or C_Q <= 0 becomes 1e-4):
# thrust and torque per Omega^2 at the floor, 0 when there is none.
R_KT_FLOOR = 21  # floor rho D^4 / (4 pi^2)
R_KQ_FLOOR = 22  # floor rho D^5 / (4 pi^2)
N_ROTOR_COLS = 23

# Columns of the surface table (m, N_SURF_COLS).
S_OUT = 0
S_TORQUE = 1  # 1..3 N m per unit
S_FORCE = 4  # 4..6 N per unit
S_DEFL = 7  # 7..9 aileron, elevator, rudder deflection, rad per unit (aero controls)
N_SURF_COLS = 10
