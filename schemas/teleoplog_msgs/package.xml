<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>teleoplog_msgs</name>
  <version>0.1.0</version>
  <description>
    The custom messages of teleoplog logs: the predictor's state at each tick, the
    operator packets as the robot received them, the robot's status, and the named
    vector of earlier logs (docs/log-format.md). Every other topic uses standard types.
  </description>
  <maintainer email="teleoplog@example.org">teleoplog</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>std_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
