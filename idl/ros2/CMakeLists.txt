# The ROS 2 build of the interface package afsd (colcon build in a ROS 2 workspace): every msg/*.idl
# that idl/ros2/ros2-interfaces.cmake wrote from afsd-feeder's idl/. Not part of afsd-feeder's own
# build (ROS 2 is not in Debian 12).
cmake_minimum_required(VERSION 3.8)
project(afsd)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
file(GLOB interfaces RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/msg/*.idl)
rosidl_generate_interfaces(${PROJECT_NAME} ${interfaces})
ament_export_dependencies(rosidl_default_runtime)
ament_package()
