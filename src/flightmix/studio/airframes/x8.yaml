# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: x8
description: >
  X8 (four coaxial pairs), laid out like the canned X8 mixer (PRIMARY_MIXER = 8): pairs at 45,
  135, 225 and 315 degrees, upper rotors (odd numbers) CCW, lower ones CW.
mass_kg: 3.2
battery_max_v: 16.8
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:
  - {output: 0, arm_m: 0.3, angle_deg: 45, z_m: -0.04, spin: CCW}
  - {output: 1, arm_m: 0.3, angle_deg: 45, z_m: 0.04, spin: CW}
  - {output: 2, arm_m: 0.3, angle_deg: 135, z_m: -0.04, spin: CCW}
  - {output: 3, arm_m: 0.3, angle_deg: 135, z_m: 0.04, spin: CW}
  - {output: 4, arm_m: 0.3, angle_deg: 225, z_m: -0.04, spin: CCW}
  - {output: 5, arm_m: 0.3, angle_deg: 225, z_m: 0.04, spin: CW}
  - {output: 6, arm_m: 0.3, angle_deg: 315, z_m: -0.04, spin: CCW}
  - {output: 7, arm_m: 0.3, angle_deg: 315, z_m: 0.04, spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.06, 0.06, 0.1]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.03
body_drag_area_m2: 0.03          # C_D x area
battery_resistance_ohm: 0.015
