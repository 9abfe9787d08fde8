# Issue 13's first plant scenario: the iCub on its pole (fixed base), all four limbs moving
# through their range (PD setpoint sines of 5-20 s periods on the shoulders, elbows, hips and
# knees), every proximal F/T sensor with an offset of 20-100 N and 1-5 N m per axis, a drift of
# 1 N/min (0.05 N m/min), a bias random walk and white noise, and 5-10 N pushes of 2 s on the
# hands and the lower legs, each limb every 15 s (alternating between two directions). 180 s.
# truth.ft_offsets holds the sensor model's offsets (docs/sim.md), the truth of
# `wbe replay --track-offsets` (scripts/offsets_figures.py, docs/estimator.md).
description: offset tracking - hanging on the pole, four limbs moving, periodic pushes
duration: 180.0
time_step: 0.001
base: {mode: fixed, position: [0.0, 0.0, 1.0], rpy: [0.0, 0.0, 0.0]}
initial_pose:
  l_shoulder_pitch: -0.7
  l_shoulder_roll: 0.8
  l_shoulder_yaw: 0.3
  l_elbow: 1.0
  r_shoulder_pitch: -0.7
  r_shoulder_roll: 0.8
  r_shoulder_yaw: 0.3
  r_elbow: 1.0
  l_hip_pitch: 0.5
  l_hip_roll: 0.3
  l_knee: -0.8
  r_hip_pitch: 0.5
  r_hip_roll: 0.3
  r_knee: -0.8
actuators: ../actuators.yaml
control:
  pd:
    kp: 40.0
    kd: 0.5
    gravity_feedforward: true
    # Offsets from the initial pose [rad]; ranges stay inside the URDF limits.
    setpoints:
      l_shoulder_pitch: {type: sine, amplitude: 0.6, frequency: 0.0833}   # 12 s
      l_shoulder_roll: {type: sine, amplitude: 0.5, frequency: 0.0588}    # 17 s
      l_shoulder_yaw: {type: sine, amplitude: 0.4, frequency: 0.1111}     # 9 s
      l_elbow: {type: sine, amplitude: 0.6, frequency: 0.1429}            # 7 s
      r_shoulder_pitch: {type: sine, amplitude: 0.6, frequency: 0.0714, phase: 1.0}   # 14 s
      r_shoulder_roll: {type: sine, amplitude: 0.5, frequency: 0.0526, phase: 2.0}    # 19 s
      r_shoulder_yaw: {type: sine, amplitude: 0.4, frequency: 0.1, phase: 0.5}        # 10 s
      r_elbow: {type: sine, amplitude: 0.6, frequency: 0.1667, phase: 1.5}            # 6 s
      l_hip_pitch: {type: sine, amplitude: 0.6, frequency: 0.0769}        # 13 s
      l_hip_roll: {type: sine, amplitude: 0.25, frequency: 0.0556}        # 18 s
      l_knee: {type: sine, amplitude: 0.6, frequency: 0.125}              # 8 s
      r_hip_pitch: {type: sine, amplitude: 0.6, frequency: 0.0667, phase: 2.5}   # 15 s
      r_hip_roll: {type: sine, amplitude: 0.25, frequency: 0.05, phase: 1.0}     # 20 s
      r_knee: {type: sine, amplitude: 0.6, frequency: 0.2, phase: 0.7}           # 5 s
# Each limb is pushed every 15 s (two directions, each every 30 s), 2 s at full force with
# 0.1 s ramps; the limbs take turns 3.75 s apart. Lower legs: 0.12 m down the shank from the
# knee (the l_lower_leg frame's origin).
pushes:
  - {frame: l_hand, force: [0.0, 0.0, -8.0], axes: world, start: 5.0, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: l_hand, force: [5.0, 3.0, 0.0], axes: world, start: 20.0, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_hand, force: [0.0, -6.0, 4.0], axes: world, start: 8.75, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_hand, force: [-7.0, 0.0, -7.0], axes: world, start: 23.75, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: l_lower_leg, point: [0.0, 0.0, -0.12], force: [10.0, 0.0, 0.0], axes: world, start: 12.5, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: l_lower_leg, point: [0.0, 0.0, -0.12], force: [0.0, 5.0, -3.0], axes: world, start: 27.5, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_lower_leg, point: [0.0, 0.0, -0.12], force: [-6.0, -6.0, 0.0], axes: world, start: 16.25, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_lower_leg, point: [0.0, 0.0, -0.12], force: [0.0, 0.0, 9.0], axes: world, start: 31.25, ramp: 0.1, duration: 2.0, period: 30.0}
sensors:
  seed: 13
  # Per-sensor offsets [N, N m] in each sensor's URDF frame; drift 1 N/min = 0.0167 N/s on
  # every force axis and 0.05 N m/min on every moment axis (signs vary); random walk
  # 0.01 N/sqrt(s) (0.13 N over 180 s) and 5e-4 N m/sqrt(s); white noise 0.1 N and 0.005 N m.
  ft_sensors:
    l_arm_ft:
      offset: [35.0, -62.0, 20.0, 1.5, -4.0, 2.5]
      drift: [0.0167, -0.0167, 0.0167, 0.00083, -0.00083, 0.00083]
      random_walk: [0.01, 0.01, 0.01, 0.0005, 0.0005, 0.0005]
      stddev: [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]
    r_arm_ft:
      offset: [-48.0, 27.0, 95.0, -2.0, 1.0, -5.0]
      drift: [-0.0167, 0.0167, 0.0167, -0.00083, 0.00083, 0.00083]
      random_walk: [0.01, 0.01, 0.01, 0.0005, 0.0005, 0.0005]
      stddev: [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]
    l_leg_ft:
      offset: [80.0, 22.0, -55.0, 3.0, 4.5, -1.2]
      drift: [0.0167, 0.0167, -0.0167, 0.00083, -0.00083, -0.00083]
      random_walk: [0.01, 0.01, 0.01, 0.0005, 0.0005, 0.0005]
      stddev: [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]
    r_leg_ft:
      offset: [-25.0, -100.0, 40.0, -3.5, 2.0, 1.0]
      drift: [-0.0167, -0.0167, 0.0167, 0.00083, 0.00083, -0.00083]
      random_walk: [0.01, 0.01, 0.01, 0.0005, 0.0005, 0.0005]
      stddev: [0.1, 0.1, 0.1, 0.005, 0.005, 0.005]
