# foxglove_bridge: the joint's topics and services over the Foxglove WebSocket protocol.
/**/foxglove_bridge:
  ros__parameters:
    host: 127.0.0.1                  # anything else exposes the joint to the network
    port: 8765                       # 0: any free port (logged)
    discovery_period_s: 0.5
    service_timeout_s: 5.0
    publish_topics: [stiffness_setpoint, position_setpoint, joint_trajectory]
    # topics: the joint's topics by default (see vsa_ros/params.py JOINT_TOPICS)
    # services: clear_faults, drives/*, recorder/{pause,split}
