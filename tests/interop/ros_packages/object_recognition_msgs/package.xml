<?xml version="1.0"?>
<package format="3">
  <name>object_recognition_msgs</name>
  <version>2.0.0</version>
  <description>Test-only build of object_recognition_msgs/ObjectType (wg-perception/object_recognition_msgs, branch ros2).</description>
  <maintainer email="gcs-planner@example.com">gcs-planner developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>builtin_interfaces</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
