# The 5 N push on the left hand with white noise on the F/T sensors (tests/sim/fixtures:
# sigma = 0.2 N per force axis, 0.005 N m per moment axis, seed 3). The hand's force is the arm
# sensor's force rotated, so its error is that noise: a 3-D Gaussian with sigma = 0.2 N per axis
# exceeds 6 sigma = 1.2 N with probability 3e-7 per sample, < 3e-4 over the 700 samples of the
# window. Add 0.05 N for the service's finite-difference ddq (push_left_hand.yaml): 1.25 N. The
# mean error must vanish with the noise's zero mean: over 700 samples the mean of one axis has
# sigma 0.2 / sqrt(700) = 0.0076 N; 5 of those, 0.04 N, bounds it.
# Since wbe sim --dds sends the plant's accelerations (joints: control_msgs/DynamicJointState;
# base: geometry_msgs/AccelStamped) the service differentiates nothing and the error is at
# rounding (about 1e-13); the bound below is kept for a bridge that sends no accelerations.
description: 5 N push at the left hand, F/T noise on
scenario: ../../sim/fixtures/noisy_ft_push.yaml
duration: 1.0
expect:
  - metric: contact_force_error
    frame: l_hand
    window: [0.3, 1.0]
    tolerance: 1.25
    why: 6 sigma of the F/T force noise + the finite-difference ddq bound
  - metric: contact_force_bias
    frame: l_hand
    window: [0.3, 1.0]
    tolerance: 0.04
    why: 5 sigma of the mean of 700 samples of zero-mean noise
  - metric: samples_lost
    tolerance: 0
  - metric: service_exit
    tolerance: 0
