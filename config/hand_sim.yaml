# hand_sim: the simulated hand in MuJoCo (msg_docs/hand.md). The hand itself (fingers,
# links, cable routing, MuJoCo settings, the object) is in hand.yaml.
/**/hand_sim:
  ros__parameters:
    hand_file: ''                      # '' = the installed config/hand.yaml
    routing: ''                        # '' = hand.yaml's (serial); or through_axis
    publish_rate_hz: 100.0             # motor_states, joint_states, sim/* [Hz of sim time]
    realtime_factor: 1.0               # sim seconds per wall second (at most)
    publish_clock: false               # drive /clock (vsa-bringup sim sets it, msg_docs/sim.md)
    with_object: true                  # the cylinder on its stand
    seed: 0                            # pot noise seed
    motor:
      profile_velocity_rad_s: 3.0      # EPOS4 PPM profile velocity [rad/s at the output]
      profile_acceleration_rad_s2: 30.0
      gear_ratio: 150.0
      encoder_counts_per_rev: 2048     # 512-line encoder, quadrature
    pot:
      noise_std_v: 0.001               # ADC input noise [V]
      adc_bits: 12                     # 0 ... 5 V
      # per channel, e.g. index_mcp: {volts_per_rad: 0.9549, offset_v: 2.5} (defaults: 5 V
      # over 300 deg; 0.5 V at 0 rad for a lever, 2.5 V for a joint)
    stiffness_probe_nm: 0.005          # sim/measure_stiffness: +-this torque on each joint
    stiffness_probe_rad: 0.001         # sim/restoring_stiffness: +-this displacement [rad]
    fault:                             # switchable at run time (ros2 param set)
      stall_motor: ''                  # e.g. index_pip_upper
      drop_finger: ''                  # e.g. thumb: its motor_states and pots stop
      freeze_pot: ''                   # e.g. index_mcp_lever_upper: its reading freezes
      drop_motor_feedback: false       # no motor_states at all
