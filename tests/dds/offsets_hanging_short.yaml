# A short offsets_hanging (issue 13) for tests/dds/offsets_serve_test.py: fixed base (the iCub
# on its pole), elbows and knees moving (voltage sines on top of the holding PD), every F/T
# sensor with a 20-100 N, 1-5 N m offset per axis, a drift of 1 N/min on the forces and
# 0.06 N m/min on the moments, and noise. No push: the test is the service's side (tracking
# converges, the offsets persist across restarts), not the contact test. Keys: docs/sim.md.
description: short offsets_hanging - fixed base, limbs moving, F/T offsets and drift
duration: 8.0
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
actuators: ../../config/actuators.yaml
control:
  pd: {kp: 40.0, kd: 0.5, gravity_feedforward: true}
  voltages:
    l_elbow: {type: sine, amplitude: 4.0, frequency: 0.5, start: 0.0, duration: 100.0}
    r_elbow: {type: sine, amplitude: 4.0, frequency: 0.4, start: 0.0, duration: 100.0}
    l_knee: {type: sine, amplitude: 6.0, frequency: 0.3, start: 0.0, duration: 100.0}
    r_knee: {type: sine, amplitude: 6.0, frequency: 0.25, start: 0.0, duration: 100.0}
sensors:
  seed: 13
  ft_sensors:
    l_arm_ft:
      offset: [35.0, -20.0, 60.0, 1.5, -2.0, 3.0]
      drift: [0.0167, 0.0167, 0.0167, 0.001, 0.001, 0.001]
      stddev: [0.3, 0.3, 0.3, 0.01, 0.01, 0.01]
    r_arm_ft:
      offset: [-45.0, 25.0, 80.0, -1.0, 2.5, -4.0]
      drift: [-0.0167, 0.0167, -0.0167, -0.001, 0.001, -0.001]
      stddev: [0.3, 0.3, 0.3, 0.01, 0.01, 0.01]
    l_leg_ft:
      offset: [50.0, 100.0, -30.0, 2.0, 5.0, -1.5]
      drift: [0.0167, -0.0167, 0.0167, 0.001, -0.001, 0.001]
      stddev: [0.3, 0.3, 0.3, 0.01, 0.01, 0.01]
    r_leg_ft:
      offset: [-70.0, 40.0, 20.0, -3.0, 1.0, 4.5]
      drift: [-0.0167, -0.0167, 0.0167, -0.001, -0.001, 0.001]
      stddev: [0.3, 0.3, 0.3, 0.01, 0.01, 0.01]
