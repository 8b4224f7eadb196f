# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down.
# The figures are illustrative: replace them with your own before flying.
flightmix_airframe: 1
name: vtail
description: >
  V-tail fixed wing wired like the canned INVERTED_VTAIL mixer (PRIMARY_MIXER = 10): out0
  aileron, out1 and out2 the two ruddervators, out4 the motor. A positive command on out1 pitches
  the nose down and yaws it right; on out2 it pitches up and yaws right.
mass_kg: 1.9
battery_max_v: 12.6
propeller: {diameter_in: 10, ct: 0.1, cq: 0.006}
motor: {resistance_ohm: 0.1, kv_rpm_per_v: 1000, no_load_current_a: 0.7}
rotors:
  - {name: motor, output: 4, position_m: [-0.45, 0, 0], axis: [1, 0, 0], spin: CW, pwm_rate_hz: 50}
surfaces:
  - {name: aileron, output: 0, torque_per_unit: [3.0, 0, 0]}
  - {name: ruddervator_l, output: 1, torque_per_unit: [0, -2.0, 1.2]}
  - {name: ruddervator_r, output: 2, torque_per_unit: [0, 2.0, 1.2]}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.09, 0.08, 0.16]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.04
body_drag_area_m2: 0.02          # C_D x area
battery_resistance_ohm: 0.02
