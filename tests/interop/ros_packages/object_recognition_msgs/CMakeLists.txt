# A test-only build of the object_recognition_msgs type moveit_msgs needs, from the definition vendored
# in tests/data/ros_interfaces/object_recognition_msgs (launch_scripts/install_ros.sh copies them in).
cmake_minimum_required(VERSION 3.8)
project(object_recognition_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
set(deps builtin_interfaces)
foreach(d ${deps})
  find_package(${d} REQUIRED)
endforeach()

file(GLOB msgs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} msg/*.msg)
file(GLOB srvs RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} srv/*.srv)
rosidl_generate_interfaces(${PROJECT_NAME} ${msgs} ${srvs} DEPENDENCIES ${deps})

ament_export_dependencies(rosidl_default_runtime)
ament_package()
