# The localisation suite's standing pokes (docs/localisation.md): the floating base on the
# ground, the crouched pose of standing.yaml, 20 seeded points on each of the torso's and two
# arm links' collision surfaces, 5-20 N within 30 deg of the inward normal, one at a time. The
# legs are not localised here (the ground pushes on the feet); the torso is (nothing holds the
# base). The truth log records each poke's link, point and force (truth.poke).
description: localisation suite - random pokes on torso and arms, standing
duration: 45.0
time_step: 0.001
base: {mode: standing, position: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
initial_pose:
  l_hip_pitch: 0.2
  r_hip_pitch: 0.2
  l_knee: -0.4
  r_knee: -0.4
  l_ankle_pitch: -0.2
  r_ankle_pitch: -0.2
  l_shoulder_pitch: -0.3
  r_shoulder_pitch: -0.3
  l_shoulder_roll: 0.3
  r_shoulder_roll: 0.3
  l_elbow: 0.6
  r_elbow: 0.6
actuators: ../actuators.yaml
control:
  pd: {kp: 200.0, kd: 2.0, gravity_feedforward: true}
contacts:
  friction: 1.0
pokes:
  links: [chest, root_link, l_forearm, r_upper_arm, l_hand]
  per_link: 20
  seed: 2
  force: [5.0, 20.0]
  cone_deg: 30.0
  start: 0.5
  ramp: 0.05
  hold: 0.25
  gap: 0.1
sensors:
  seed: 2
  ft: {stddev: [0.05, 0.05, 0.05, 0.005, 0.005, 0.005]}
