"""The ROS 2 layer: thin nodes over the pure modules. The only place that imports rclpy."""
