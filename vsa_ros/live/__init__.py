"""Live view without a ROS install: the Foxglove WebSocket side of the joint (no rclpy).

`schemas` gives the ``ros2msg`` text of each message and service type and turns JSON into
CDR; `client_publish` decides what a WebSocket client may publish; `layout` builds the
Foxglove layout shipped in config/foxglove/. The node is vsa_ros/nodes/foxglove_bridge.py.
"""
