# A trajectory controller's state, stamped at its update.
std_msgs/Header header

string[] joint_names
trajectory_msgs/JointTrajectoryPoint reference  # the setpoint
trajectory_msgs/JointTrajectoryPoint feedback  # the latest measurement
trajectory_msgs/JointTrajectoryPoint error  # reference - feedback
trajectory_msgs/JointTrajectoryPoint output  # what the controller commands

string[] multi_dof_joint_names
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_reference
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_feedback
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_error
trajectory_msgs/MultiDOFJointTrajectoryPoint multi_dof_output
float64 speed_scaling_factor
