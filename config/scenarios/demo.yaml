# The demo (README's first command, scripts/demo.sh): fixed base, holding a pose, while
# scripted pushes hit the hands: left, right, both, each 1.5 s long with 0.2 s ramps, every
# 2.5 s, in varying directions and sizes. 60 s long; scripts/demo.sh starts it again when it ends.
description: demo - pushes on both hands while holding a pose
duration: 60.0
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
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 1.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 3.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 6.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 6.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 4.0, 0.0], axes: world, start: 8.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], axes: world, start: 11.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 13.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 13.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 16.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 18.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 21.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 21.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 4.0, 0.0], axes: world, start: 23.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], axes: world, start: 26.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 28.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 28.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 31.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 33.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 36.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 36.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 4.0, 0.0], axes: world, start: 38.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], axes: world, start: 41.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 43.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [-4.0, 0.0, -3.0], axes: world, start: 43.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 46.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, -5.0], axes: world, start: 48.5, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 51.0, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [3.0, 0.0, 0.0], axes: world, start: 51.0, ramp: 0.2, duration: 1.5}
  - {frame: l_hand, point: [0.0, 0.0, 0.0], force: [0.0, 4.0, 0.0], axes: world, start: 53.5, ramp: 0.2, duration: 1.5}
  - {frame: r_hand, point: [0.0, 0.0, 0.0], force: [0.0, 0.0, 8.0], axes: world, start: 56.0, ramp: 0.2, duration: 1.5}
sensors:
  seed: 1
