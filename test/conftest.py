"""Session-wide test environment: DDS stays on this machine, one ROS domain per session."""

import os

# Set before anything imports rclpy: Fast DDS reads these when the first context starts.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ['ROS_DOMAIN_ID'] = str(10 + os.getpid() % 150)
