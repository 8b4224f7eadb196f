# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above. The motor and propeller figures
# are illustrative: replace them with your own measurements before flying.
flightmix_airframe: 1
name: hex-tilted
description: >
  Hexacopter X with every rotor tilted 10 degrees about its arm, alternately one way and the
  other (non-planar thrust): it can push forward and sideways without tilting, so all six
  wrench axes are controlled.
mass_kg: 2.8
battery_max_v: 16.8
propeller: {diameter_in: 10, ct: 0.11, cq: 0.0072}
motor: {resistance_ohm: 0.12, kv_rpm_per_v: 920, no_load_current_a: 0.5}
rotors:   # axis = cos(10 deg) [0, 0, -1] +- sin(10 deg) (tangent to the ring)
  - {output: 0, arm_m: 0.275, angle_deg: 30, axis: [-0.086824089, 0.150383733, -0.984807753], spin: CCW}
  - {output: 1, arm_m: 0.275, angle_deg: 90, axis: [0.173648178, 0, -0.984807753], spin: CW}
  - {output: 2, arm_m: 0.275, angle_deg: 150, axis: [-0.086824089, -0.150383733, -0.984807753], spin: CCW}
  - {output: 3, arm_m: 0.275, angle_deg: 210, axis: [-0.086824089, 0.150383733, -0.984807753], spin: CW}
  - {output: 4, arm_m: 0.275, angle_deg: 270, axis: [0.173648178, 0, -0.984807753], spin: CCW}
  - {output: 5, arm_m: 0.275, angle_deg: 330, axis: [-0.086824089, -0.150383733, -0.984807753], spin: CW}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.042, 0.042, 0.075]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.03
body_drag_area_m2: 0.03          # C_D x area
battery_resistance_ohm: 0.015
