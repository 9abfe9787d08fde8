# Actuators of the simulated iCub (wbe sim). Every value and the reason for it is in
# docs/sim.md ("Actuators"). Loading is strict: an unknown key, an unknown joint, a joint in two
# groups or a non-positive parameter is an error naming this file, the line and the key.
#
# Model per motor:  V = R i + L di/dt + K_e w,  tau_m = K_t i,  rotor inertia J, viscous b and
# Coulomb c friction (rotor side), gear N; a coupling psi_dot = T theta_dot per group (paper
# eq. 1 and 3), torques by eq. 2; a joint-side spring K and damper D between the transmission and
# the link. SI units; rotor-side quantities before the gear.

# Motor-ODE substeps per 1 ms plant step (implicit damping, exact stick/slip).
substeps: 4

# Three classes standing for the paper's motors: the big shoulder motor (40 N m at the joint),
# the medium ones (20 N m), and the small brushed motors of the wrist and neck. Stall torque at
# the joint = N K_t V_max / R: 40, 20 and 6 N m at 12 V.
motor_classes:
  large:
    resistance: 1.5          # [ohm]
    inductance: 0.0          # [H] neglected: L/R < 0.5 ms, far above every mode of interest
    torque_constant: 0.05    # [N m/A]
    back_emf_constant: 0.05  # [V s/rad] = K_t in SI for a brushless motor
    rotor_inertia: 2.0e-5    # [kg m^2]; 0.2 kg m^2 reflected through N^2
    viscous_friction: 2.0e-5 # [N m s/rad]
    coulomb_friction: 4.0e-3 # [N m]; 0.4 N m at the joint
    gear_ratio: 100          # harmonic drive CSD 100:1
    voltage_limit: 12.0      # [V] PWM saturation
  medium:
    resistance: 2.1
    inductance: 0.0
    torque_constant: 0.035
    back_emf_constant: 0.035
    rotor_inertia: 1.0e-5
    viscous_friction: 1.0e-5
    coulomb_friction: 2.0e-3
    gear_ratio: 100
    voltage_limit: 12.0
  small:
    resistance: 4.0
    inductance: 0.0
    torque_constant: 0.02
    back_emf_constant: 0.02
    rotor_inertia: 2.0e-6
    viscous_friction: 2.0e-6
    coulomb_friction: 1.0e-3
    gear_ratio: 100
    voltage_limit: 12.0

default_class: medium
default_transmission: {stiffness: 1000.0, damping: 1.0}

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

# Per joint: the motor class of a directly driven joint, and the joint-side spring K [N m/rad]
# and damper D [N m s/rad]. K is (2 pi f)^2 M_jj for a target locked-rotor frequency f with
# M_jj the joint-space inertia at the test pose (docs/sim.md has the table); the elbow's is
# tuned so that its u -> tau response peaks near 5 Hz (paper Fig. 6). D gives ~10 % damping.
joints:
  l_shoulder_pitch: {stiffness: 180.0, damping: 0.7}
  l_shoulder_roll: {stiffness: 180.0, damping: 0.7}
  l_shoulder_yaw: {stiffness: 30.0, damping: 0.12}
  l_elbow: {motor: medium, stiffness: 22.0, damping: 0.06}
  l_wrist_prosup: {motor: small, stiffness: 5.0, damping: 0.01}
  l_wrist_pitch: {motor: small, stiffness: 14.0, damping: 0.03}
  l_wrist_yaw: {motor: small, stiffness: 14.0, damping: 0.03}
  r_shoulder_pitch: {stiffness: 180.0, damping: 0.7}
  r_shoulder_roll: {stiffness: 180.0, damping: 0.7}
  r_shoulder_yaw: {stiffness: 30.0, damping: 0.12}
  r_elbow: {motor: medium, stiffness: 22.0, damping: 0.06}
  r_wrist_prosup: {motor: small, stiffness: 5.0, damping: 0.01}
  r_wrist_pitch: {motor: small, stiffness: 14.0, damping: 0.03}
  r_wrist_yaw: {motor: small, stiffness: 14.0, damping: 0.03}
  torso_pitch: {stiffness: 1600.0, damping: 6.0}
  torso_roll: {motor: large, stiffness: 1200.0, damping: 4.5}
  torso_yaw: {stiffness: 740.0, damping: 3.0}
  neck_pitch: {motor: small, stiffness: 130.0, damping: 0.35}
  neck_roll: {motor: small, stiffness: 100.0, damping: 0.27}
  neck_yaw: {motor: small, stiffness: 36.0, damping: 0.1}
  # Legs: stiff enough to stand (the ankle must beat m g h ~ 160 N m/rad of the whole robot).
  l_hip_pitch: {motor: large, stiffness: 1500.0, damping: 5.0}
  l_hip_roll: {motor: large, stiffness: 1500.0, damping: 5.0}
  l_hip_yaw: {motor: medium, stiffness: 300.0, damping: 0.3}
  l_knee: {motor: large, stiffness: 1000.0, damping: 2.0}
  l_ankle_pitch: {motor: medium, stiffness: 1500.0, damping: 0.5}
  l_ankle_roll: {motor: medium, stiffness: 800.0, damping: 0.25}
  r_hip_pitch: {motor: large, stiffness: 1500.0, damping: 5.0}
  r_hip_roll: {motor: large, stiffness: 1500.0, damping: 5.0}
  r_hip_yaw: {motor: medium, stiffness: 300.0, damping: 0.3}
  r_knee: {motor: large, stiffness: 1000.0, damping: 2.0}
  r_ankle_pitch: {motor: medium, stiffness: 1500.0, damping: 0.5}
  r_ankle_roll: {motor: medium, stiffness: 800.0, damping: 0.25}
