# robot_state_publisher: the description's URDF on robot_description, its frames on /tf
# (msg_docs/robot_description.md).
/**/robot_state_publisher:
  ros__parameters:
    hand_file: ''                      # '' = the single joint (config/joint.yaml)
    publish_frequency_hz: 100.0        # most /tf messages per second [Hz]
    frame_prefix: ''                   # before every frame id (several robots on one /tf)
