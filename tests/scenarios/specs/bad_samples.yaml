# Malformed joint states (an unknown joint name, a missing joint, a NaN, a short velocity
# vector, a stamp going backwards; 20 of each) injected beside the plant's stream. Each must be
# dropped and counted by cause in the status, the plant's own samples all estimated, and the
# service alive at the end.
description: malformed samples injected beside the plant's stream
scenario: static_pose
duration: 1.0
inject:
  bad_samples: {after: 0.2, each: 20}
expect:
  - metric: dropped_mismatch
    tolerance: 0
    why: every injected sample counted under its cause, nothing else dropped
  - metric: samples_lost
    tolerance: 0
  - metric: service_exit
    tolerance: 0
