# Fixed base, no contact: the robot holds a pose with its joint PD (in voltage). The F/T sensors
# read the distal weights; every actuator state is in the truth. Keys: docs/sim.md.
description: fixed base, arms forward, holding still
duration: 1.0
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
  l_hip_pitch: 0.3
  r_hip_pitch: 0.3
  l_knee: -0.3
  r_knee: -0.3
  torso_pitch: 0.1
actuators: ../actuators.yaml
control:
  pd: {kp: 40.0, kd: 0.5, gravity_feedforward: true}
sensors:
  seed: 1
