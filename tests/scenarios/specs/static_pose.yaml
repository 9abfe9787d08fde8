# Fixed base, holding a pose, nothing touching the robot: every limb's tau_e must be ~0.
# The plant's F/T noise is off in this scenario (config/scenarios/static_pose.yaml), so what is
# left is the service's finite-difference ddq of the PD-held joints (a few mrad/s^2 once the
# start-up transient has gone) times the limbs' inertia (< 0.1 kg m^2): well under 0.01 N m.
# Since wbe sim --dds sends the plant's accelerations (joints: control_msgs/DynamicJointState;
# base: geometry_msgs/AccelStamped) the service differentiates nothing and the error is at
# rounding (about 1e-13); the bound below is kept for a bridge that sends no accelerations.
description: fixed base, holding a pose, no contact
scenario: static_pose
duration: 1.0
expect:
  - metric: tau_e_abs
    window: [0.3, 1.0]
    tolerance: 0.01
    why: no external wrench; residual = model ddq error (noise off)
  - metric: samples_lost
    tolerance: 0
    why: lock-step, reliable QoS
  - metric: service_exit
    tolerance: 0
