# epos4_driver for one finger of three joints (config/finger.yaml): 6 EPOS4, each joint's
# pair of motors on a bus of its own at 1 kHz, as the hand's (presets/hand_drives.yaml).
# The 9 pots on the drives' analog inputs: per joint, the upper drive reads its lever (AI1)
# and the joint (AI2), the lower drive its lever (AI1).
/**/epos4_driver:
  ros__parameters:
    buses: [finger_mcp, finger_pip, finger_dip]
    bus:
      finger_mcp: {interface: socketcan, channel: can0, bitrate: 1000000, cycle_hz: 1000.0, drives: [finger_mcp_upper, finger_mcp_lower]}
      finger_pip: {interface: socketcan, channel: can1, bitrate: 1000000, cycle_hz: 1000.0, drives: [finger_pip_upper, finger_pip_lower]}
      finger_dip: {interface: socketcan, channel: can2, bitrate: 1000000, cycle_hz: 1000.0, drives: [finger_dip_upper, finger_dip_lower]}
    bus_load_limit_pct: 70.0
    master_node_id: 127
    master_heartbeat_ms: 100
    publish_rate_hz: 100.0
    command_timeout_s: 0.5
    enable_on_start: true
    auto_reset_faults: false
    # pot_raw/<channel> [V] -> hand_pots -> joint_states.
    analog_channels: [finger_mcp, finger_pip, finger_dip, finger_mcp_lever_upper, finger_mcp_lever_lower, finger_pip_lever_upper, finger_pip_lever_lower, finger_dip_lever_upper, finger_dip_lever_lower]
    analog:
      finger_mcp_lever_upper: 'finger_mcp_upper:1'
      finger_mcp: 'finger_mcp_upper:2'
      finger_mcp_lever_lower: 'finger_mcp_lower:1'
      finger_pip_lever_upper: 'finger_pip_upper:1'
      finger_pip: 'finger_pip_upper:2'
      finger_pip_lever_lower: 'finger_pip_lower:1'
      finger_dip_lever_upper: 'finger_dip_upper:1'
      finger_dip: 'finger_dip_upper:2'
      finger_dip_lever_lower: 'finger_dip_lower:1'
    finger_mcp_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    finger_mcp_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    finger_pip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    finger_pip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    finger_dip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    finger_dip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
