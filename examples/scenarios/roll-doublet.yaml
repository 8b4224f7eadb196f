# flightmix scenario (docs/scenarios.md): hover, then a roll doublet and a gain change.
flightmix_scenario: 1
name: roll-doublet
duration_s: 10
vehicle: multirotor
events:
  - {t_s: 0, rc: {us: [1500, 1500, 2000, 1500, 1000, 1000, 1000, 1000]}}
  - {t_s: 0, offboard: {mode: angle, roll: 0, pitch: 0, yaw_rate: 0}}
  - {t_s: 0, altitude: 2.0}
  - {t_s: 0.05, arm: true}
  - {t_s: 3, offboard: {mode: angle, roll: 0.15, pitch: 0, yaw_rate: 0}}
  - {t_s: 3, step: {signal: roll, target: 0.15}}
  - {t_s: 4, offboard: {mode: angle, roll: -0.15, pitch: 0, yaw_rate: 0}}
  - {t_s: 5, offboard: {mode: angle, roll: 0, pitch: 0, yaw_rate: 0}}
  - {t_s: 6, set: {PID_ROLL_ANG_P: 0.2}, label: more roll gain}
  - {t_s: 7, offboard: {mode: angle, roll: 0.15, pitch: 0, yaw_rate: 0}}
