# epos4_driver for the hand of the thesis' next step (§5.3): 3 fingers x 3 joints, 18 EPOS4.
# At 1 kHz one 1 Mbit/s bus carries two drives within the 70 % worst-case limit (56 % with
# heartbeats), so each joint's pair of motors has a bus of its own: 9 buses.
# (benchmarks/bench_can.py: `hand_buses`). Start it against 18 VirtualEpos4 with
#   vsa-bringup virtual_can --hardware config/presets/hand_drives.yaml
# Each bus may run in its own driver process (a node per finger): split `buses` accordingly.
/**/epos4_driver:
  ros__parameters:
    buses: [index_mcp, index_pip, index_dip, middle_mcp, middle_pip, middle_dip, thumb_mcp, thumb_pip, thumb_dip]
    bus:
      index_mcp: {interface: socketcan, channel: can0, bitrate: 1000000, cycle_hz: 1000.0, drives: [index_mcp_upper, index_mcp_lower]}
      index_pip: {interface: socketcan, channel: can1, bitrate: 1000000, cycle_hz: 1000.0, drives: [index_pip_upper, index_pip_lower]}
      index_dip: {interface: socketcan, channel: can2, bitrate: 1000000, cycle_hz: 1000.0, drives: [index_dip_upper, index_dip_lower]}
      middle_mcp: {interface: socketcan, channel: can3, bitrate: 1000000, cycle_hz: 1000.0, drives: [middle_mcp_upper, middle_mcp_lower]}
      middle_pip: {interface: socketcan, channel: can4, bitrate: 1000000, cycle_hz: 1000.0, drives: [middle_pip_upper, middle_pip_lower]}
      middle_dip: {interface: socketcan, channel: can5, bitrate: 1000000, cycle_hz: 1000.0, drives: [middle_dip_upper, middle_dip_lower]}
      thumb_mcp: {interface: socketcan, channel: can6, bitrate: 1000000, cycle_hz: 1000.0, drives: [thumb_mcp_upper, thumb_mcp_lower]}
      thumb_pip: {interface: socketcan, channel: can7, bitrate: 1000000, cycle_hz: 1000.0, drives: [thumb_pip_upper, thumb_pip_lower]}
      thumb_dip: {interface: socketcan, channel: can8, bitrate: 1000000, cycle_hz: 1000.0, drives: [thumb_dip_upper, thumb_dip_lower]}
    bus_load_limit_pct: 70.0
    master_node_id: 127
    master_heartbeat_ms: 100
    publish_rate_hz: 100.0
    command_timeout_s: 0.5
    enable_on_start: true
    auto_reset_faults: false
    # The 27 pots on the drives' analog inputs, as the single joint's: per joint, the upper
    # drive reads its lever (AI1) and the joint (AI2), the lower drive its lever (AI1).
    # pot_raw/<channel> [V] -> hand_pots -> joint_states.
    analog_channels: [index_mcp, index_pip, index_dip, middle_mcp, middle_pip, middle_dip, thumb_mcp, thumb_pip, thumb_dip, index_mcp_lever_upper, index_mcp_lever_lower, index_pip_lever_upper, index_pip_lever_lower, index_dip_lever_upper, index_dip_lever_lower, middle_mcp_lever_upper, middle_mcp_lever_lower, middle_pip_lever_upper, middle_pip_lever_lower, middle_dip_lever_upper, middle_dip_lever_lower, thumb_mcp_lever_upper, thumb_mcp_lever_lower, thumb_pip_lever_upper, thumb_pip_lever_lower, thumb_dip_lever_upper, thumb_dip_lever_lower]
    analog:
      index_mcp_lever_upper: 'index_mcp_upper:1'
      index_mcp: 'index_mcp_upper:2'
      index_mcp_lever_lower: 'index_mcp_lower:1'
      index_pip_lever_upper: 'index_pip_upper:1'
      index_pip: 'index_pip_upper:2'
      index_pip_lever_lower: 'index_pip_lower:1'
      index_dip_lever_upper: 'index_dip_upper:1'
      index_dip: 'index_dip_upper:2'
      index_dip_lever_lower: 'index_dip_lower:1'
      middle_mcp_lever_upper: 'middle_mcp_upper:1'
      middle_mcp: 'middle_mcp_upper:2'
      middle_mcp_lever_lower: 'middle_mcp_lower:1'
      middle_pip_lever_upper: 'middle_pip_upper:1'
      middle_pip: 'middle_pip_upper:2'
      middle_pip_lever_lower: 'middle_pip_lower:1'
      middle_dip_lever_upper: 'middle_dip_upper:1'
      middle_dip: 'middle_dip_upper:2'
      middle_dip_lever_lower: 'middle_dip_lower:1'
      thumb_mcp_lever_upper: 'thumb_mcp_upper:1'
      thumb_mcp: 'thumb_mcp_upper:2'
      thumb_mcp_lever_lower: 'thumb_mcp_lower:1'
      thumb_pip_lever_upper: 'thumb_pip_upper:1'
      thumb_pip: 'thumb_pip_upper:2'
      thumb_pip_lever_lower: 'thumb_pip_lower:1'
      thumb_dip_lever_upper: 'thumb_dip_upper:1'
      thumb_dip: 'thumb_dip_upper:2'
      thumb_dip_lever_lower: 'thumb_dip_lower:1'
    index_mcp_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    index_mcp_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    index_pip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    index_pip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    index_dip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    index_dip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_mcp_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_mcp_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_pip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_pip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_dip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    middle_dip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_mcp_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_mcp_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_pip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_pip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_dip_upper: {node_id: 1, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
    thumb_dip_lower: {node_id: 2, mode: csp, encoder_pulses: 512, gear_ratio: 150.0, zero_offset_inc: 0}
