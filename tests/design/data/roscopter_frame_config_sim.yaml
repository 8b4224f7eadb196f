# A roscopter frame configuration (multirotor_frame_config.yaml format) RECONSTRUCTED for the
# test of the convenience script's published output: rosflight/rosflight_ros_pkgs
# rosflight_sim/params/multirotor_firmware/multirotor_mixing_matrix_params.yaml (commit 811a9be)
# holds the script's matrix with Fz entries -5814.79, Qx/Qy entries +-25303.71 and Qz entries
# +-267065.89. The configuration that produced it was not found; this one is the roscopter
# config (commit 130dcfa) with prop_ct and prop_cq solved from the Fz and Qz entries (the Qx/Qy
# entries then follow from the motor positions and check the rest). Not a real propeller.
num_motors: 4
motor_positions:
  - [0.2298, 0.2298, 0]
  - [-0.2298, 0.2298, 0]
  - [-0.2298, -0.2298, 0]
  - [0.2298, -0.2298, 0]
motor_orientations:
  - [0, 0, -1]
  - [0, 0, -1]
  - [0, 0, -1]
  - [0, 0, -1]
motor_directions: [-1, 1, -1, 1]
vehicle_mass: 3.5
motor_resistance: 0.085
air_density: 1.225
motor_kv: 0.02894
no_load_current: 1.01
prop_diameter: 0.381
max_voltage: 25.0
prop_ct: 0.0657551
prop_cq: 0.003757685
