cmake_minimum_required(VERSION 3.8)
project(rotation_converter_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/AxisAngleStamped.msg"
  "msg/EulerWithCovarianceStamped.msg"
  "srv/Convert.srv"
  DEPENDENCIES std_msgs geometry_msgs
)

# Drops include folders the ROS 2 wheels from PyPI name but do not have (see the file).
include(cmake/drop_missing_include_dirs.cmake)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
