# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down.
# rosflight_sim's default fixed wing ("Anaconda", params/anaconda_dynamics.yaml at rosflight_sim
# 68729f2): its mass, inertia, air density, propeller polynomials, motor and the Beard & McLain
# coefficients it uses (docs/firmware/simulator.md sections 3.1, 3.2, 3.7). For flightmix sim.
flightmix_airframe: 1
name: fixedwing-sim
description: >
  rosflight_sim's default fixed wing, wired like the canned FIXEDWING mixer (PRIMARY_MIXER = 9):
  out0 aileron, out1 elevator, out2 rudder, out4 the tractor motor. The surfaces' torque_per_unit
  is what full deflection (40 degrees) gives at 15 m/s (used by the mixer design only); in the
  simulator they act through the aero block.
mass_kg: 4.5
battery_max_v: 24.0                 # V_max
air_density: 1.2682                 # rho
propeller:
  diameter_m: 0.381                 # D_prop
  ct_poly: [0.06288743, -0.02704452, -0.31320732]   # CT_0, CT_1, CT_2 (ct defaults to CT_0)
  cq_poly: [0.00614891, -0.0106795, -0.011779]      # CQ_0, CQ_1, CQ_2
motor: {resistance_ohm: 0.042, kv_v_s_per_rad: 0.01705, no_load_current_a: 1.5}  # R_motor, KQ, I_0
rotors:
  # torque about -x_body (rosflight_sim: L = ... - Q_p): CCW seen from in front.
  - {name: motor, output: 4, position_m: [0.3, 0, 0], axis: [1, 0, 0], spin: CCW, pwm_rate_hz: 50}
surfaces:
  - {name: aileron, output: 0, torque_per_unit: [18.31, 0, 0]}
  - {name: elevator, output: 1, torque_per_unit: [0, 12.05, 0]}
  - {name: rudder, output: 2, torque_per_unit: [0, 0, 7.43]}
# Simulation only (flightmix sim).
# Jxx, Jyy, Jzz of rosflight_sim. Its Jxz = 0.06 is left out: with it the tensor's principal
# moments (0.239, 0.378, 0.628) break the triangle inequality, so no rigid body has them and
# flightmix refuses the tensor.
inertia_kg_m2: [0.24855, 0.3784, 0.618]
servo_time_constant_s: 0.01          # servo_tau
servo_rate_per_s: 20
aero:
  wing_area_m2: 0.52                 # wing_s
  wing_span_m: 2.08                  # wing_b
  wing_chord_m: 0.235                # wing_c
  oswald_efficiency: 0.9             # hard-coded in rosflight_sim
  cl_0: 0.506                        # C_L_O
  cl_alpha: 5.61
  cl_q: 7.95
  cl_delta_e: 0.13
  cd_p: 0.043                        # C_D_p: parasitic drag
  cd_q: 0.0
  cd_delta_e: 0.0135
  cy_0: 0.0
  cy_beta: -0.98
  cy_p: 0.0
  cy_r: 0.0
  cy_delta_a: 0.075
  cy_delta_r: 0.19
  cell_0: 0.0
  cell_beta: -0.13
  cell_p: -0.51
  cell_r: 0.25
  cell_delta_a: 0.17
  cell_delta_r: 0.0024
  cm_0: 0.135
  cm_alpha: -2.74
  cm_q: -38.21
  cm_delta_e: -0.99
  cn_0: 0.0
  cn_beta: 0.1301
  cn_p: -0.0364
  cn_r: -0.1541
  cn_delta_a: -0.011
  cn_delta_r: -0.069
  controls:
    # 40 degrees full deflection; signs so that +1 command gives the surface's torque_per_unit
    # (+delta_e is trailing edge down, nose down: the elevator's +1 is -delta_e).
    - {surface: aileron, rad_per_unit: [0.6981317, 0.0, 0.0]}
    - {surface: elevator, rad_per_unit: [0.0, -0.6981317, 0.0]}
    - {surface: rudder, rad_per_unit: [0.0, 0.0, -0.6981317]}
