# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: hex-x
description: >
  Hexacopter X, laid out like the canned HEX_X mixer (PRIMARY_MIXER = 4): rotor 1 at 30 degrees
  (clockwise from the nose) CCW, then every 60 degrees alternating CW and CCW.
mass_kg: 2.6
battery_max_v: 16.8
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, arm_m: 0.275, angle_deg: 30, spin: CCW}
  - {output: 1, arm_m: 0.275, angle_deg: 90, spin: CW}
  - {output: 2, arm_m: 0.275, angle_deg: 150, spin: CCW}
  - {output: 3, arm_m: 0.275, angle_deg: 210, spin: CW}
  - {output: 4, arm_m: 0.275, angle_deg: 270, spin: CCW}
  - {output: 5, arm_m: 0.275, angle_deg: 330, spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.04, 0.04, 0.072]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.03
body_drag_area_m2: 0.03          # C_D x area
battery_resistance_ohm: 0.015
