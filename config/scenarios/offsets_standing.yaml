# Issue 13's second plant scenario: the iCub standing on the ground (floating base, the mesh
# hulls of standing.yaml), its arms moving (PD setpoint sines of 6-19 s periods on the
# shoulders and elbows), 5-10 N pushes of 2 s on the hands, each hand every 15 s, and the same
# F/T offsets, drift, random walk and noise as offsets_hanging. 180 s. The leg sensors carry
# the robot: their leaves hold the soles, so their offsets are unobservable
# (docs/offset_tracking.md, supports); scripts/offsets_figures.py runs it with
# offset_tracking.supports [l_sole, r_sole].
description: offset tracking - standing, arms moving, pushes on the hands
duration: 180.0
time_step: 0.001
base: {mode: standing, position: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}
initial_pose:
  l_hip_pitch: 0.2
  r_hip_pitch: 0.2
  l_knee: -0.4
  r_knee: -0.4
  l_ankle_pitch: -0.2
  r_ankle_pitch: -0.2
  l_shoulder_pitch: -0.6
  r_shoulder_pitch: -0.6
  l_shoulder_roll: 0.6
  r_shoulder_roll: 0.6
  l_shoulder_yaw: 0.2
  r_shoulder_yaw: 0.2
  l_elbow: 1.0
  r_elbow: 1.0
actuators: ../actuators.yaml
control:
  pd:
    kp: 200.0
    kd: 2.0
    gravity_feedforward: true
    setpoints:
      l_shoulder_pitch: {type: sine, amplitude: 0.5, frequency: 0.0833}   # 12 s
      l_shoulder_roll: {type: sine, amplitude: 0.4, frequency: 0.0588}    # 17 s
      l_shoulder_yaw: {type: sine, amplitude: 0.3, frequency: 0.1111}     # 9 s
      l_elbow: {type: sine, amplitude: 0.6, frequency: 0.1429}            # 7 s
      r_shoulder_pitch: {type: sine, amplitude: 0.5, frequency: 0.0714, phase: 1.0}   # 14 s
      r_shoulder_roll: {type: sine, amplitude: 0.4, frequency: 0.0526, phase: 2.0}    # 19 s
      r_shoulder_yaw: {type: sine, amplitude: 0.3, frequency: 0.1, phase: 0.5}        # 10 s
      r_elbow: {type: sine, amplitude: 0.6, frequency: 0.1667, phase: 1.5}            # 6 s
pushes:
  - {frame: l_hand, force: [0.0, 0.0, -8.0], axes: world, start: 5.0, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: l_hand, force: [5.0, 3.0, 0.0], axes: world, start: 20.0, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_hand, force: [0.0, -6.0, 4.0], axes: world, start: 12.5, ramp: 0.1, duration: 2.0, period: 30.0}
  - {frame: r_hand, force: [-7.0, 0.0, -7.0], axes: world, start: 27.5, ramp: 0.1, duration: 2.0, period: 30.0}
contacts:
  friction: 1.0
sensors:
  seed: 13
  # The same sensor errors as offsets_hanging (see there).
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
