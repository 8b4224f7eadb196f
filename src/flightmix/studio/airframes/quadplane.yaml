# flightmix airframe file (docs/airframe-format.md). Body frame NED: x forward, y right, z down;
# positions from the centre of gravity. Spin is seen from above (for the pusher, whose thrust
# points forward: seen from in front). The figures are illustrative: replace them with yours.
flightmix_airframe: 1
name: quadplane
description: >
  Quadplane: four lift motors in an X (outputs 0..3), aileron, elevator and rudder servos
  (outputs 4..6, 50 Hz), and a pusher on output 8 (its own PWM timer on Varmint boards). Output
  7 is unused. The pusher has the lift rotors' motor and propeller: with USE_MOTOR_PARAM = 1
  (the physical design) the firmware turns every motor output into a throttle with the one
  shared motor model. A pusher with its own motor or propeller needs the rotor's own
  `propeller:` and `motor:` here and a --normalised design. The surface figures hold at cruise
  airspeed; in hover they give little, and the lift motors carry the attitude control.
mass_kg: 4.5
battery_max_v: 25.2
air_density: 1.2
propeller: {diameter_in: 13, ct: 0.1, cq: 0.0055}
motor: {resistance_ohm: 0.1, kv_rpm_per_v: 500, no_load_current_a: 0.6}
rotors:
  - {name: lift_fr, output: 0, position_m: [0.30, 0.35, 0], spin: CCW}
  - {name: lift_br, output: 1, position_m: [-0.30, 0.35, 0], spin: CW}
  - {name: lift_bl, output: 2, position_m: [-0.30, -0.35, 0], spin: CCW}
  - {name: lift_fl, output: 3, position_m: [0.30, -0.35, 0], spin: CW}
  - name: pusher
    output: 8
    position_m: [-0.55, 0, -0.02]
    axis: [1, 0, 0]
    spin: CW
    pwm_rate_hz: 490
surfaces:
  - {name: aileron, output: 4, torque_per_unit: [6.0, 0, 0]}
  - {name: elevator, output: 5, torque_per_unit: [0, 5.0, 0]}
  - {name: rudder, output: 6, torque_per_unit: [0, 0, 2.0]}
# Simulation only (flightmix sim): estimates for this size of vehicle; measure your own.
inertia_kg_m2: [0.35, 0.3, 0.6]       # Jxx, Jyy, Jzz about the CG, body axes
motor_time_constant_s: 0.04
body_drag_area_m2: 0.05          # C_D x area
battery_resistance_ohm: 0.015
