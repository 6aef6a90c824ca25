cmake_minimum_required(VERSION 3.10)
project(simulation_interfaces)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Result.msg"
  "msg/SimulationState.msg"
  "msg/EntityState.msg"
  "srv/ResetSimulation.srv"
  "srv/StepSimulation.srv"
  "srv/GetSimulationState.srv"
  "srv/SetSimulationState.srv"
  "srv/SetEntityState.srv"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
