# sim_plant: replaces drives, motors, mechanisms, joint and potentiometers.
# Mechanism and link weight come from mechanism.yaml.
/**/sim_plant:
  ros__parameters:
    step_s: 0.001                      # physics step [s] (1 kHz)
    publish_rate_hz: 100.0             # motor_states, pot_raw/*, sim/* [Hz of sim time]
    realtime_factor: 1.0               # sim seconds per wall second (at most)
    publish_clock: false               # drive /clock (vsa-bringup sim sets it, msg_docs/sim.md)
    seed: 0                            # noise seed
    truth_file: ''                     # a mechanism file of the true mechanism ('' = believed)
    truth:                             # changes on top of it (model error)
      spring_rate_scale: 1.0           # true spring rate / believed
      pretension_offset_mm: 0.0        # true pretension - believed [mm]
      cable_constant_scale: 1.0
      joint_radius_scale: 1.0
    motor:
      profile_velocity_rad_s: 3.0      # EPOS4 PPM profile velocity [rad/s at the output]
      profile_acceleration_rad_s2: 30.0
      gear_ratio: 150.0
      encoder_counts_per_rev: 2048     # quadrature counts per motor turn (512 lines x 4)
    dynamics:
      inertia_kg_m2: 2.0e-5            # 20 g, 50 mm link plus joint pulley
      viscous_nm_s_per_rad: 1.0e-3
      coulomb_nm: 1.0e-4
      hard_limit_rad: 1.45             # mechanical stop
      slot_friction: 0.0               # roller friction, fraction of the cable tension
    pot:
      noise_std_v: 0.001
      adc_bits: 12
      adc_range_v: 5.0
      lever_upper: {volts_per_rad: 0.954929658551372, offset_v: 0.5}   # 5 V over 300 deg
      lever_lower: {volts_per_rad: 0.954929658551372, offset_v: 0.5}
      finger_joint: {volts_per_rad: 0.954929658551372, offset_v: 2.5}
    fault:                              # all off; settable at run time (ros2 param set)
      freeze_pot: ''                   # '', lever_upper, lever_lower or finger_joint
      drop_motor_feedback: false
      stall_motor: ''                  # '', motor_upper or motor_lower
