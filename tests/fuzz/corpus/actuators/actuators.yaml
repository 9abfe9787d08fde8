# Actuators of the simulated iCub (wbe sim): the plant's part. The motors themselves (classes
# R, K_t, K_e, N, voltage limit; couplings; which joint has which motor) are in motors.yaml,
# shared with the controller; this file adds what only the plant needs: the rotor side of each
# motor class, the joint-side springs and dampers, and the ODE substeps. Every value and the
# reason for it is in docs/sim.md ("Actuators"). Loading is strict: an unknown key, an unknown
# joint or class, or a non-positive parameter is an error naming the file, the line and the key.
#
# Model per motor:  V = R i + L di/dt + K_e w,  tau_m = K_t i,  rotor inertia J, viscous b and
# Coulomb c friction (rotor side), gear N; a coupling psi_dot = T theta_dot per group (paper
# eq. 1 and 3), torques by eq. 2; a joint-side spring K and damper D between the transmission and
# the link. SI units; rotor-side quantities before the gear.

# The shared motor description, relative to this file.
motors: motors.yaml

# Motor-ODE substeps per 1 ms plant step (implicit damping, exact stick/slip).
substeps: 4

# The rotor side of each class of motors.yaml (a class not listed here gets the built-in
# defaults of docs/sim.md).
motor_classes:
  large:
    inductance: 0.0          # [H] neglected: L/R < 0.5 ms, far above every mode of interest
    rotor_inertia: 2.0e-5    # [kg m^2]; 0.2 kg m^2 reflected through N^2
    viscous_friction: 2.0e-5 # [N m s/rad]
    coulomb_friction: 4.0e-3 # [N m]; 0.4 N m at the joint
  medium:
    inductance: 0.0
    rotor_inertia: 1.0e-5
    viscous_friction: 1.0e-5
    coulomb_friction: 2.0e-3
  small:
    inductance: 0.0
    rotor_inertia: 2.0e-6
    viscous_friction: 2.0e-6
    coulomb_friction: 1.0e-3

default_transmission: {stiffness: 1000.0, damping: 1.0}

# Per joint: the joint-side spring K [N m/rad] and damper D [N m s/rad]. K is (2 pi f)^2 M_jj
# for a target locked-rotor frequency f with M_jj the joint-space inertia at the test pose
# (docs/sim.md has the table); the elbow's is tuned so that its u -> tau response peaks near
# 5 Hz (paper Fig. 6). D gives ~10 % damping.
joints:
  l_shoulder_pitch: {stiffness: 180.0, damping: 0.7}
  l_shoulder_roll: {stiffness: 180.0, damping: 0.7}
  l_shoulder_yaw: {stiffness: 30.0, damping: 0.12}
  l_elbow: {stiffness: 22.0, damping: 0.06}
  l_wrist_prosup: {stiffness: 5.0, damping: 0.01}
  l_wrist_pitch: {stiffness: 14.0, damping: 0.03}
  l_wrist_yaw: {stiffness: 14.0, damping: 0.03}
  r_shoulder_pitch: {stiffness: 180.0, damping: 0.7}
  r_shoulder_roll: {stiffness: 180.0, damping: 0.7}
  r_shoulder_yaw: {stiffness: 30.0, damping: 0.12}
  r_elbow: {stiffness: 22.0, damping: 0.06}
  r_wrist_prosup: {stiffness: 5.0, damping: 0.01}
  r_wrist_pitch: {stiffness: 14.0, damping: 0.03}
  r_wrist_yaw: {stiffness: 14.0, damping: 0.03}
  torso_pitch: {stiffness: 1600.0, damping: 6.0}
  torso_roll: {stiffness: 1200.0, damping: 4.5}
  torso_yaw: {stiffness: 740.0, damping: 3.0}
  neck_pitch: {stiffness: 130.0, damping: 0.35}
  neck_roll: {stiffness: 100.0, damping: 0.27}
  neck_yaw: {stiffness: 36.0, damping: 0.1}
  # Legs: stiff enough to stand (the ankle must beat m g h ~ 160 N m/rad of the whole robot).
  l_hip_pitch: {stiffness: 1500.0, damping: 5.0}
  l_hip_roll: {stiffness: 1500.0, damping: 5.0}
  l_hip_yaw: {stiffness: 300.0, damping: 0.3}
  l_knee: {stiffness: 1000.0, damping: 2.0}
  l_ankle_pitch: {stiffness: 1500.0, damping: 0.5}
  l_ankle_roll: {stiffness: 800.0, damping: 0.25}
  r_hip_pitch: {stiffness: 1500.0, damping: 5.0}
  r_hip_roll: {stiffness: 1500.0, damping: 5.0}
  r_hip_yaw: {stiffness: 300.0, damping: 0.3}
  r_knee: {stiffness: 1000.0, damping: 2.0}
  r_ankle_pitch: {stiffness: 1500.0, damping: 0.5}
  r_ankle_roll: {stiffness: 800.0, damping: 0.25}
