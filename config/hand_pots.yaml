# hand_pots: the hand's 27 potentiometers -> joint_states (msg_docs/hand.md): every joint
# (<joint>) and both of its levers (<joint>_lever_upper, <joint>_lever_lower). Volts come
# from pot_raw/<channel> (the epos4_driver publishes the drives' analog inputs there:
# config/presets/hand_drives.yaml wires them; in sim the plant publishes its ADC's; where
# vsa-bringup runs that node in the same process, it hands them over in process) or from
# one Linux IIO device.
/**/hand_pots:
  ros__parameters:
    hand_file: ''                      # '' = the installed config/hand.yaml
    routing: ''                        # (the channels do not depend on it)
    source: topic                      # topic (pot_raw/<channel>) or iio
    rate_hz: 100.0                     # joint_states rate [Hz]
    median_window: 5                   # samples (odd; 1 = off)
    lowpass_cutoff_hz: 20.0
    freeze_timeout_s: 0.5              # an unchanged raw value for this long = fault
    sample_timeout_s: 0.2              # no sample for this long = channel invalid
    iio_device: /sys/bus/iio/devices/iio:device0
    # Per channel, as pot_sensor's (defaults: a joint 2.5 V, a lever 0.5 V at 0 rad, 300 deg
    # across 5 V; a joint's band its limit + 0.1 rad, a lever's -0.05 ... 2 rad), e.g.
    # index_mcp: {volts_a: 2.5, angle_a_rad: 0.0, volts_b: 3.4549, angle_b_rad: 1.0,
    #             min_v: 0.05, max_v: 4.95, min_rad: -1.0, max_rad: 1.0, iio_index: 0}
