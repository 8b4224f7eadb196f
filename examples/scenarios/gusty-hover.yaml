# flightmix scenario (docs/scenarios.md): hover at 2 m, a side gust, then a 20 % battery drop.
flightmix_scenario: 1
name: gusty-hover
duration_s: 12
vehicle: multirotor
events:
  # RC transmitter: sticks centred, throttle stick full (TAKE_MIN_THR = 1 lets the lower of
  # the RC and offboard throttles win), switches off.
  - {t_s: 0, rc: {us: [1500, 1500, 2000, 1500, 1000, 1000, 1000, 1000]}}
  # The companion computer: offboard angle mode, level, no yaw rate.
  - {t_s: 0, offboard: {mode: angle, roll: 0, pitch: 0, yaw_rate: 0}}
  # Altitude hold (outside the firmware: it writes only the offboard throttle).
  - {t_s: 0, altitude: 2.0}
  - {t_s: 0.05, arm: true}
  - {t_s: 4, gust: {velocity_m_s: [0, 5, 0], duration_s: 2}, label: side gust}
  - {t_s: 8, battery: {voltage_v: 13.4}, label: battery sag}
