<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.4</version>
  <description>
    The part of tf2_msgs (Jazzy, 0.36.4) that vsa_ros publishes: TFMessage, as published
    upstream, so that its type hash, and so the wire, is the upstream package's.
  </description>
  <maintainer email="vsa_ros@example.org">vsa_ros developers</maintainer>
  <license>BSD-3-Clause</license>
  <url type="website">https://github.com/ros2/geometry2</url>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>
  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
