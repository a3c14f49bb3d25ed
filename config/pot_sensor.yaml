# pot_sensor: volts -> joint_states. Two-point calibration per channel: the reading at two
# known angles; readings or angles outside [min, max] mark the channel invalid.
/**/pot_sensor:
  ros__parameters:
    source: topic                      # topic (pot_raw/<channel>) or iio (Linux IIO sysfs)
    rate_hz: 100.0
    median_window: 5
    lowpass_cutoff_hz: 20.0
    freeze_timeout_s: 0.5
    sample_timeout_s: 0.2
    iio_device: /sys/bus/iio/devices/iio:device0
    lever_upper:
      {volts_a: 0.5, angle_a_rad: 0.0, volts_b: 1.454929658551372, angle_b_rad: 1.0,
       min_v: 0.05, max_v: 4.95, min_rad: -0.05, max_rad: 2.0, iio_index: 0}
    lever_lower:
      {volts_a: 0.5, angle_a_rad: 0.0, volts_b: 1.454929658551372, angle_b_rad: 1.0,
       min_v: 0.05, max_v: 4.95, min_rad: -0.05, max_rad: 2.0, iio_index: 1}
    finger_joint:
      {volts_a: 2.5, angle_a_rad: 0.0, volts_b: 3.454929658551372, angle_b_rad: 1.0,
       min_v: 0.05, max_v: 4.95, min_rad: -1.5, max_rad: 1.5, iio_index: 2}
