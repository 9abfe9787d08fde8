# Motors of the iCub: what the controller (eq. 10) and the plant (wbe sim) share. Read by the
# plant's config/actuators.yaml (`motors: motors.yaml`) and by the service's configuration
# (config/icub.yaml, `controller.motors`). Every key is documented in docs/config.md ("Motors");
# the values and the reasons for them are in docs/sim.md ("Actuators"). Loading is strict: an
# unknown key, a joint in two groups or a non-positive parameter is an error naming this file,
# the line and the key.
#
# Per motor: V = R i + K_e w, tau_m = K_t i, gear N; a coupling psi_dot = T theta_dot per group
# (paper eq. 1 and 3), torques by eq. 2. SI units. The controller's S = R / (N K_t) and
# B = N^2 K_t K_e / R come from these numbers.

# Three classes standing for the paper's motors: the big shoulder motor (40 N m at the joint),
# the medium ones (20 N m), and the small brushed motors of the wrist and neck. Stall torque at
# the joint = N K_t V_max / R: 40, 20 and 6 N m at 12 V. Their rotor-side data (inertia,
# friction, inductance) is the plant's, in actuators.yaml.
motor_classes:
  large:
    resistance: 1.5          # [ohm]
    torque_constant: 0.05    # [N m/A]
    back_emf_constant: 0.05  # [V s/rad] = K_t in SI for a brushless motor
    gear_ratio: 100          # harmonic drive CSD 100:1
    voltage_limit: 12.0      # [V] PWM saturation
  medium:
    resistance: 2.1
    torque_constant: 0.035
    back_emf_constant: 0.035
    gear_ratio: 100
    voltage_limit: 12.0
  small:
    resistance: 4.0
    torque_constant: 0.02
    back_emf_constant: 0.02
    gear_ratio: 100
    voltage_limit: 12.0

# The class of every joint neither in a group nor under `joints`.
default_class: medium

groups:
  # Eq. (1): psi_dot = T_mj theta_dot over [pitch, roll, yaw]; r is the pulley ratio.
  l_shoulder:
    coupling: shoulder
    pulley_ratio: 0.6154     # 40/65
    joints: [l_shoulder_pitch, l_shoulder_roll, l_shoulder_yaw]
    motors: [large, medium, medium]
  r_shoulder:
    coupling: shoulder
    pulley_ratio: 0.6154
    joints: [r_shoulder_pitch, r_shoulder_roll, r_shoulder_yaw]
    motors: [large, medium, medium]
  # Eq. (3): the waist differential over [pitch, yaw]; torso_roll has its own motor.
  torso:
    coupling: waist
    pulley_ratio: 0.5
    joints: [torso_pitch, torso_yaw]
    motors: [large, large]

# The motor class of each directly driven joint (one motor, named after the joint).
joints:
  l_elbow: medium
  l_wrist_prosup: small
  l_wrist_pitch: small
  l_wrist_yaw: small
  r_elbow: medium
  r_wrist_prosup: small
  r_wrist_pitch: small
  r_wrist_yaw: small
  torso_roll: large
  neck_pitch: small
  neck_roll: small
  neck_yaw: small
  l_hip_pitch: large
  l_hip_roll: large
  l_hip_yaw: medium
  l_knee: large
  l_ankle_pitch: medium
  l_ankle_roll: medium
  r_hip_pitch: large
  r_hip_roll: large
  r_hip_yaw: medium
  r_knee: large
  r_ankle_pitch: medium
  r_ankle_roll: medium
