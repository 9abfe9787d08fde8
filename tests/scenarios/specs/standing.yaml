# Floating base standing on rigid ground: the two sole wrenches carry the whole weight. The
# base motion comes from the IMU; noise is off. A standing robot sways by a few mm/s^2 after
# settling: 1 % of m g bounds the dynamic part (33 kg * 0.03 m/s^2 = 1 N = 0.3 % of m g).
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
    why: 0.3 % of m g (finite-difference ddq, IMU moved to the base)
  - metric: samples_lost
    tolerance: 0
  - metric: service_exit
    tolerance: 0
