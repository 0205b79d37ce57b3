# Baxter's arm command; scripts/setup.sh builds this into .venv/.
cmake_minimum_required(VERSION 3.16)
project(baxter_core_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/JointCommand.msg"
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
