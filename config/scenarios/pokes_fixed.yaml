# The localisation suite's fixed-base pokes (docs/localisation.md): the base on a pole, every
# joint held by the PD, 20 seeded points on each of ten arm and leg links' collision surfaces,
# 5-20 N within 30 deg of the inward normal, one poke at a time (round robin over the links).
# The truth log records each poke's link, point and force (truth.poke).
description: localisation suite - random pokes on arms and legs, fixed base
duration: 90.0
time_step: 0.001
base: {mode: fixed, position: [0.0, 0.0, 0.6], rpy: [0.0, 0.0, 0.0]}
initial_pose:
  l_shoulder_pitch: -0.5
  l_shoulder_roll: 0.4
  l_shoulder_yaw: 0.2
  l_elbow: 0.9
  r_shoulder_pitch: -0.5
  r_shoulder_roll: 0.4
  r_shoulder_yaw: 0.2
  r_elbow: 0.9
  torso_pitch: 0.1
  l_hip_pitch: 0.3
  l_knee: -0.5
  r_hip_pitch: 0.3
  r_knee: -0.5
actuators: ../actuators.yaml
control:
  pd: {kp: 40.0, kd: 0.5, gravity_feedforward: true}
pokes:
  links: [l_upper_arm, l_forearm, l_hand, r_upper_arm, r_forearm, r_hand, l_upper_leg,
          l_lower_leg, r_upper_leg, r_lower_leg]
  per_link: 20
  seed: 1
  force: [5.0, 20.0]
  cone_deg: 30.0
  start: 0.3
  ramp: 0.05
  hold: 0.25
  gap: 0.1
sensors:
  seed: 1
  ft: {stddev: [0.05, 0.05, 0.05, 0.005, 0.005, 0.005]}
