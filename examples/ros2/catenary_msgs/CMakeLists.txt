cmake_minimum_required(VERSION 3.8)
project(catenary_msgs)
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
rosidl_generate_interfaces(${PROJECT_NAME} "msg/RigMeasurement.msg" "msg/RigCommand.msg"
  "msg/EmulatorState.msg")
ament_package()
