# epos4_driver: two Maxon EPOS4 on one CAN bus (CANopen, CiA 402).
# Positions are rad at the gearhead output; zero_offset_inc is the drive position [inc] of
# our 0 (cable just taut at the zero-stiffness configuration), applied on our side.
# Buses: each named in `buses` has bus.<name>.{interface, channel, bitrate, cycle_hz, drives};
# a bus whose worst-case load exceeds bus_load_limit_pct is refused at start (the error
# names the bus, its load and the fastest rate that fits). Many drives: presets/hand_drives.yaml.
/**/epos4_driver:
  ros__parameters:
    buses: [can0]
    bus:
      can0:
        interface: socketcan
        channel: can0
        bitrate: 1000000               # bit/s
        cycle_hz: 500.0                # SYNC + RPDO rate (1 kHz fits 1 Mbit/s, see bench_can)
        drives: [motor_upper, motor_lower]
    bus_load_limit_pct: 70.0           # worst-case bit stuffing, heartbeats included
    master_node_id: 127
    master_heartbeat_ms: 100           # drives fault (0x8130) if it stops for their timeout
    cycle_realtime_priority: 0         # SCHED_FIFO priority of the one cycle thread (0: off)
    cycle_cpu_affinity: ''             # CPUs it may run on ('' any; e.g. '1' or '2,3')
    publish_rate_hz: 100.0
    command_timeout_s: 0.5             # stale motor_commands -> hold and report
    enable_on_start: true
    auto_reset_faults: false           # faults are reset on request (drives/clear_faults)
    motor_upper:
      node_id: 1
      mode: csp                        # csp or ppm
      encoder_pulses: 512              # lines per motor turn (0x3010:01), 4 counts each
      gear_ratio: 150.0
      zero_offset_inc: 0
      min_rad: -0.5
      max_rad: 8.0
      profile_velocity_rad_s: 3.0
      profile_acceleration_rad_s2: 30.0
      quick_stop_deceleration_rad_s2: 60.0
      following_error_window_rad: 0.05
      heartbeat_ms: 50
      master_heartbeat_timeout_ms: 300
      pulley_radius_m: 0.011972        # R_M: motor current -> cable tension (effort)
      gear_efficiency: 0.7             # driving the load; back-driven, up to 1/0.7^2 more
      jam_tension_n: 65.0              # held above this: a jammed cable (springs: 44 N at 80 deg)
    motor_lower:
      node_id: 2
      mode: csp
      encoder_pulses: 512
      gear_ratio: 150.0
      zero_offset_inc: 0
      min_rad: -0.5
      max_rad: 8.0
      profile_velocity_rad_s: 3.0
      profile_acceleration_rad_s2: 30.0
      quick_stop_deceleration_rad_s2: 60.0
      following_error_window_rad: 0.05
      heartbeat_ms: 50
      master_heartbeat_timeout_ms: 300
      pulley_radius_m: 0.011972
      gear_efficiency: 0.7
      jam_tension_n: 65.0
    analog:                            # pots wired to the drives' analog inputs
      lever_upper: 'motor_upper:1'
      finger_joint: 'motor_upper:2'
      lever_lower: 'motor_lower:1'
