# Floating base standing on rigid ground: the two sole wrenches carry the whole weight. The
# base motion comes from the IMU; noise is off. A standing robot sways by a few mm/s^2 after
# settling: 1 % of m g bounds the dynamic part (33 kg * 0.03 m/s^2 = 1 N = 0.3 % of m g).
# Since wbe sim --dds sends the plant's accelerations (joints: control_msgs/DynamicJointState;
# base: geometry_msgs/AccelStamped) the service differentiates nothing and the error is at
# rounding (about 1e-13); the bound below is kept for a bridge that sends no accelerations.
description: floating base standing on both soles
scenario: standing
duration: 1.0
expect:
  - metric: weight_error
    frames: [l_sole, r_sole]
    window: [0.4, 1.0]
    tolerance: 0.01
    why: 1 % of m g (sway accelerations after settling)
  - metric: contact_force_error
    frame: l_sole
    window: [0.4, 1.0]
    tolerance: 1.0
    why: 0.3 % of m g (the finite-difference ddq bound, IMU moved to the base)
  - metric: samples_lost
    tolerance: 0
  - metric: service_exit
    tolerance: 0
