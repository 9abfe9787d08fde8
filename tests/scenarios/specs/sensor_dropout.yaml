# The plant stops publishing every F/T sensor from 0.4 s for 0.2 s while the right arm is under
# the service's impedance control (so its setpoints are non-zero before the fault). An F/T
# sample more than 2 ms older than the joint state is stale (the suite's estimator.stale_after),
# which makes the estimates invalid; the setpoints then hold, ramp and reach zero as after a late
# sample (controller.late_samples, docs/late_samples.md: hold to 3 periods after the last valid
# sample, a 10 ms ramp, so zero by about 0.415 s), and resume after 3 fresh samples when the
# sensors come back. Status is published at 10 Hz, so its windows leave one status period
# (0.1 s) of margin on each edge; setpoints are checked on every sample.
description: F/T stream killed mid-run under impedance control, then restored
scenario: static_pose
duration: 1.0
commands:
  # right_arm: K_d [N m/rad] for its 7 joints, then q_d [rad] = the scenario's pose.
  - command: set_mode
    limb: right_arm
    mode: impedance
    gains: [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3,
            -0.5, 0.4, 0.2, 0.9, 0.0, 0.0, 0.0]
faults:
  ft_dropout: {start: 0.4, duration: 0.2}
expect:
  - metric: setpoints_active
    limb: right_arm
    window: [0.05, 0.399]
    tolerance: 1.0
    why: impedance on before the fault, so the zeroing below means something
  - metric: nonzero_setpoints
    window: [0.417, 0.5995]
    tolerance: 0
    why: zero voltage once the hold (2 periods of grace) and the 10 ms ramp are over
  - metric: invalid_fraction
    window: [0.42, 0.6]
    tolerance: 1.0
    why: every status during the dropout says invalid
  - metric: setpoints_active
    limb: right_arm
    window: [0.606, 1.0]
    tolerance: 1.0
    why: recovered after 3 fresh samples (controller.late_samples.resume_samples), no command
  - metric: valid_fraction
    window: [0.75, 1.0]
    tolerance: 1.0
    why: recovered with no command
  - metric: service_exit
    tolerance: 0
