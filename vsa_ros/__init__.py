"""vsa_ros: ROS 2 software for an antagonistic cable-driven variable stiffness actuator."""
