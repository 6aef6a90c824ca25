<?xml version="1.0"?>
<package format="3">
  <name>simulation_interfaces</name>
  <version>1.0.0</version>
  <description>Local build of the part of the standard simulation_interfaces (ROS 2) that the multibot simulator serves: reset, step, simulation state and entity state. ROS 2 Jazzy has no wheel for it; the definitions are wire-compatible with the released package.</description>
  <maintainer email="dev@multibot.invalid">multibot developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
