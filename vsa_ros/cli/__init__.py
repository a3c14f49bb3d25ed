"""The command-line programs a user runs against a joint or a hand over DDS (vsa-demo,
vsa-experiment, vsa-ctl, vsa-zero, the calibration check): apart from the ROS nodes, they
import no rclpy and no messages, and talk through the clients of vsa_ros/nodes
(`JointClient`, `HandClient`, spun by `Spinner`)."""
