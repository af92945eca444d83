# A test-only build of the moveit_msgs interfaces the node uses, from the definitions vendored
# in tests/data/ros_interfaces/moveit_msgs (launch_scripts/install_ros.sh copies them in).
cmake_minimum_required(VERSION 3.8)
project(moveit_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
set(deps builtin_interfaces std_msgs geometry_msgs sensor_msgs shape_msgs trajectory_msgs object_recognition_msgs)
foreach(d ${deps})
  find_package(${d} REQUIRED)
endforeach()

file(GLOB msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} msg/*.msg)
file(GLOB srvs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} srv/*.srv)
rosidl_generate_interfaces(${PROJECT_NAME} ${msgs} ${srvs} DEPENDENCIES ${deps})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
