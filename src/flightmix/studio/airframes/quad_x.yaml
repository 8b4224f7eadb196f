# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: quad-x
description: >
  Quadcopter X, laid out like the canned QUADCOPTER_X mixer (PRIMARY_MIXER = 2): 1 front-right
  CCW, 2 back-right CW, 3 back-left CCW, 4 front-left CW (outputs 0..3).
mass_kg: 1.6
battery_max_v: 16.8          # 4S
air_density: 1.225
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, arm_m: 0.225, angle_deg: 45, spin: CCW}
  - {output: 1, arm_m: 0.225, angle_deg: 135, spin: CW}
  - {output: 2, arm_m: 0.225, angle_deg: 225, spin: CCW}
  - {output: 3, arm_m: 0.225, angle_deg: 315, spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.015, 0.015, 0.028]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.03
body_drag_area_m2: 0.02          # C_D x area
battery_resistance_ohm: 0.02
