# The paper's identification input (Sec. IV-A, Fig. 6): a voltage chirp on the left elbow
# motor, 1 -> 13 Hz, fixed base, every joint held by the PD (the elbow's own PD is weak so the
# response is mostly open loop). u is truth.actuators.voltage.l_elbow, tau is
# truth.joint_torques.l_elbow; their transfer function peaks near 5 Hz (docs/sim.md).
description: elbow voltage chirp 1-13 Hz for identification
duration: 12.5
time_step: 0.001
base: {mode: fixed, position: [0.0, 0.0, 0.6], rpy: [0.0, 0.0, 0.0]}
initial_pose:
  l_shoulder_pitch: -0.5
  l_shoulder_roll: 0.4
  l_shoulder_yaw: 0.2
  l_elbow: 0.9
  r_shoulder_pitch: -0.5
  r_shoulder_roll: 0.4
  r_elbow: 0.9
actuators: ../actuators.yaml
control:
  pd: {kp: 40.0, kd: 0.5, gravity_feedforward: true}
  voltages:
    l_elbow: {type: chirp, amplitude: 1.0, frequency: 1.0, frequency_end: 13.0, start: 0.5,
              duration: 12.0}
sensors:
  seed: 1
