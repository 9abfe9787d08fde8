# wbe default configuration: iCubGenova04 with its four proximal F/T sensors.
# Every key is documented in docs/config.md. Loading is strict: an unknown key, a wrong type
# or a duplicate key is an error that names this file, the line and the key.
# This file is also compiled into the wbe binary and used when no configuration is found.

robot:
  # A robot name (found by the model resolver, see docs/config.md) or a URDF path; a relative
  # path is relative to this file's directory.
  model: iCubGenova04
  # The frame whose motion the base input describes and the root of every Jacobian.
  base_frame: root_link
  # F/T sensors used as cuts; every other F/T sensor joint is rigid. Omit for all sensors.
  sensors: [l_arm_ft, r_arm_ft, l_leg_ft, r_leg_ft]

estimator:
  # One contact frame per sub-model: torso (with head), both arms, both legs below the thigh
  # sensors. An entry may also be {frame: F, kind: wrench|force|force_direction,
  # direction: [x, y, z]}.
  contacts: [root_link, l_hand, r_hand, l_sole, r_sole]
  # The frame whose motion the IMU reading describes (the service's IMU input).
  imu_frame: root_link
  # dq and ddq from the input (input; ddq the backward difference of dq where the transport
  # carries no accelerations, as a ROS JointState) or from encoder positions (estimate).
  derivatives: input
  derivative_cutoff_hz: 50.0
  sample_period: 0.001   # [s]
  stale_after: 0.005     # [s] an F/T reading older than this marks its sensor stale

# Per-sensor preprocessing; every part optional. Example (identity: no correction):
#   l_arm_ft:
#     offset: [0, 0, 0, 0, 0, 0]
#     calibration: 6 rows of 6 numbers
#     temperature_coefficient: [0, 0, 0, 0, 0, 0]   # per kelvin
#     reference_temperature: 25.0                    # [deg C]
#     saturation: [1000, 1000, 1000, 50, 50, 50]     # |raw| >= limit marks the sensor invalid
#     lowpass_cutoff_hz: 0                           # 0 = off
ft: {}

# Joint groups for the per-limb outputs, in publication order.
limbs:
  left_arm: [l_shoulder_pitch, l_shoulder_roll, l_shoulder_yaw, l_elbow,
             l_wrist_prosup, l_wrist_pitch, l_wrist_yaw]
  right_arm: [r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw, r_elbow,
              r_wrist_prosup, r_wrist_pitch, r_wrist_yaw]
  left_leg: [l_hip_pitch, l_hip_roll, l_hip_yaw, l_knee, l_ankle_pitch, l_ankle_roll]
  right_leg: [r_hip_pitch, r_hip_roll, r_hip_yaw, r_knee, r_ankle_pitch, r_ankle_roll]
  torso: [torso_pitch, torso_roll, torso_yaw]
  head: [neck_pitch, neck_roll, neck_yaw]

dds:
  domain_id: 0
  topic_prefix: rt/wbe/
  qos:
    reliability: reliable
    depth: 1

# The regulators of wbe serve and the experiments (eq. 10, 11, 13; docs/config.md, "controller").
controller:
  # The motor description shared with the plant, relative to this file (the embedded copy of
  # this file reads the embedded copy of motors.yaml).
  motors: motors.yaml
  lowpass_hz: 2.0                   # [Hz] pole of eq. (13); 0 = proportional eq. (10)
  impedance_rate: 8.0               # [1/s] rate a of the decoupling gain
  torque_reference_stiffness: 0.3   # [N m/rad] reference stiffness in torque mode
  min_reference_stiffness: 0.1      # [N m/rad] lower bound of it in impedance mode
  max_stiffness: 20.0               # [N m/rad] accepted K_d
  max_torque: 20.0                  # [N m] accepted |tau_d|
