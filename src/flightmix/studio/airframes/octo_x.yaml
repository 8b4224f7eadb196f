# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: octo-x
description: >
  Octocopter X, laid out like the canned OCTO_X mixer (PRIMARY_MIXER = 6): rotor 1 at 22.5
  degrees CCW, then every 45 degrees alternating. 15-inch propellers on 6S (the firmware's default
  propeller figures).
mass_kg: 8.0
battery_max_v: 25.2          # 6S
propeller: {diameter_m: 0.381, ct: 0.075, cq: 0.0045}
motor: {resistance_ohm: 0.085, kv_rpm_per_v: 330, no_load_current_a: 1.0}
rotors:
  - {output: 0, arm_m: 0.5, angle_deg: 22.5, spin: CCW}
  - {output: 1, arm_m: 0.5, angle_deg: 67.5, spin: CW}
  - {output: 2, arm_m: 0.5, angle_deg: 112.5, spin: CCW}
  - {output: 3, arm_m: 0.5, angle_deg: 157.5, spin: CW}
  - {output: 4, arm_m: 0.5, angle_deg: 202.5, spin: CCW}
  - {output: 5, arm_m: 0.5, angle_deg: 247.5, spin: CW}
  - {output: 6, arm_m: 0.5, angle_deg: 292.5, spin: CCW}
  - {output: 7, arm_m: 0.5, angle_deg: 337.5, spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.45, 0.45, 0.8]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.05
body_drag_area_m2: 0.08          # C_D x area
battery_resistance_ohm: 0.01
