# Floating base standing on flat, rigid ground (a plane, friction 1), on the convex hulls of the
# iCub meshes (the sole meshes' flat bottoms; the robot is placed with its lowest hull point on
# the ground); the joint PD in voltage holds a slightly crouched pose. For a compliant floor add
# ground_stiffness: 1.0e5 and ground_damping: 3640 under contacts (N/m, N s/m; docs/sim.md).
description: floating base standing on flat ground
duration: 2.0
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
sensors:
  seed: 1
