<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile: every participant announces itself five times a second
  instead of every 3 s (the default). A participant that starts after another is found by
  it at once, but it learns of the other only at that one's next announcement: a client
  started beside a running stack waited 0-3 s (1.7 s, 3.5 s measured) before it saw the
  stack's topics. With this profile: 0.05-0.5 s, and no CPU measurable on an idle hand.

  Use: export FASTRTPS_DEFAULT_PROFILES_FILE=<this file> on every process of the ROS graph
  (the test suite does; ROS_AUTOMATIC_DISCOVERY_RANGE still applies on top of it).
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="vsa_ros_quick_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>200000000</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
