"""The command-line programs a user runs against a joint or a hand over DDS (vsa-demo,
vsa-experiment, vsa-ctl, vsa-zero) and their client: apart from the ROS nodes
(vsa_ros/nodes), whose node plumbing they use. With the nodes, the only places that import
rclpy."""
