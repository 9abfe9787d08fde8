# A 5 N push on the left hand (full from 0.5 s): the hand wrench estimated over DDS and the left
# arm's tau_e must match the plant's truth. Noise is off, so what is left is the service's
# finite-difference ddq (JointState has no accelerations: a backward difference of dq, half a
# step late), which matters while the arm still swings after the push's ramp. The window starts
# once the joint PD has damped that swing (0.4 s after the ramp); the bounds are 1 % of the push,
# 0.05 N, and 0.01 N m on tau_e (0.05 N over the arm's levers, < 0.2 m).
# Since wbe sim --dds sends the plant's accelerations (joints: control_msgs/DynamicJointState;
# base: geometry_msgs/AccelStamped) the service differentiates nothing and the error is at
# rounding (about 1e-13); the bound below is kept for a bridge that sends no accelerations.
description: 5 N push at the left hand
scenario: push_left_hand
duration: 1.5
expect:
  - metric: contact_force_error
    frame: l_hand
    window: [0.9, 1.5]
    tolerance: 0.05
    why: 1 % of the 5 N push (noise off; the finite-difference ddq bound)
  - metric: contact_moment_error
    frame: l_hand
    window: [0.9, 1.5]
    tolerance: 0.005
    why: 0.05 N over a 0.1 m lever
  - metric: tau_e_error
    limb: left_arm
    window: [0.9, 1.5]
    tolerance: 0.01
    why: 0.05 N over the arm's levers (< 0.2 m)
  - metric: samples_lost
    tolerance: 0
  - metric: service_exit
    tolerance: 0
