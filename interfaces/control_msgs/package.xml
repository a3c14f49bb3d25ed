<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>control_msgs</name>
  <version>5.8.0</version>
  <description>
    The part of control_msgs (Jazzy, 5.8.0) that vsa_ros serves: FollowJointTrajectory and
    JointTrajectoryControllerState, field for field as published upstream, so that their type
    hashes, and so the wire, are the upstream package's.
  </description>
  <maintainer email="vsa_ros@example.org">vsa_ros developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/ros-controls/control_msgs</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>action_msgs</depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>trajectory_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
