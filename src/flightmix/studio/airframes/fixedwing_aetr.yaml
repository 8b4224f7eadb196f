# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above, which for a propeller whose
# thrust points forward means seen from in front. The figures are illustrative: replace them
# with your own before flying.
flightmix_airframe: 1
name: fixedwing-aetr
description: >
  Conventional fixed wing (aileron, elevator, throttle, rudder), wired like the canned FIXEDWING
  mixer (PRIMARY_MIXER = 9): out0 aileron (Qx), out1 elevator (Qy), out2 rudder (Qz), out4 the
  tractor motor (Fx). Surface figures are the torque at full deflection at cruise airspeed. The
  propeller's drag torque rolls the aircraft; the designed mixer trims it with the aileron.
mass_kg: 2.3
battery_max_v: 16.8
propeller: {diameter_in: 11, ct: 0.1, cq: 0.006}
motor: {resistance_ohm: 0.1, kv_rpm_per_v: 800, no_load_current_a: 0.8}
rotors:
  # CCW seen from in front = CW seen from the pilot's seat, the usual tractor propeller.
  - {name: motor, output: 4, position_m: [0.35, 0, 0], axis: [1, 0, 0], spin: CCW, pwm_rate_hz: 50}
surfaces:
  - {name: aileron, output: 0, torque_per_unit: [4.0, 0, 0]}
  - {name: elevator, output: 1, torque_per_unit: [0, 3.0, 0]}
  - {name: rudder, output: 2, torque_per_unit: [0, 0, 1.5]}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.12, 0.1, 0.2]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.04
body_drag_area_m2: 0.02          # C_D x area
battery_resistance_ohm: 0.02
