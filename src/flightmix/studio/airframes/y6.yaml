# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: y6
description: >
  Y6 (three coaxial pairs), laid out like the canned Y6 mixer (PRIMARY_MIXER = 7): pairs at 60,
  180 and 300 degrees; in each pair the upper rotor (odd number, z_m < 0) is CCW and the lower CW.
mass_kg: 2.4
battery_max_v: 16.8
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, arm_m: 0.3, angle_deg: 60, z_m: -0.04, spin: CCW}
  - {output: 1, arm_m: 0.3, angle_deg: 60, z_m: 0.04, spin: CW}
  - {output: 2, arm_m: 0.3, angle_deg: 180, z_m: -0.04, spin: CCW}
  - {output: 3, arm_m: 0.3, angle_deg: 180, z_m: 0.04, spin: CW}
  - {output: 4, arm_m: 0.3, angle_deg: 300, z_m: -0.04, spin: CCW}
  - {output: 5, arm_m: 0.3, angle_deg: 300, z_m: 0.04, spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.045, 0.045, 0.08]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.03
body_drag_area_m2: 0.03          # C_D x area
battery_resistance_ohm: 0.015
