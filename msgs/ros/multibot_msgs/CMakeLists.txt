cmake_minimum_required(VERSION 3.10)
project(multibot_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
# Every .msg/.srv in the package: the files are the source of truth (the Rust mirrors in
# msgs/src/multibot_msgs.rs are checked against them by msgs/tests/msg_files.rs).
file(GLOB MSG_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS msg/*.msg)
file(GLOB SRV_FILES RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS srv/*.srv)
rosidl_generate_interfaces(${PROJECT_NAME}
  ${MSG_FILES} ${SRV_FILES}
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
