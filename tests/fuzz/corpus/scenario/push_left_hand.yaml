# Fixed base; a 5 N push at the left hand for 2 s (ramped over 0.1 s), straight down in world
# axes, at the hand frame's origin. `wbe replay` on this log should recover it at l_hand.
description: 5 N push on the left hand for 2 s
duration: 3.0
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
actuators: ../actuators.yaml
control:
  pd: {kp: 40.0, kd: 0.5, gravity_feedforward: true}
pushes:
  - frame: l_hand
    point: [0.0, 0.0, 0.0]
    force: [0.0, 0.0, -5.0]
    axes: world
    start: 0.4
    ramp: 0.1
    duration: 2.0
sensors:
  seed: 1
