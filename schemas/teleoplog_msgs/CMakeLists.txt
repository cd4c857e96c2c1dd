# The ROS 2 interface package of teleoplog's custom messages (docs/log-format.md).
# Build it in a colcon workspace so that `ros2 bag play` and `ros2 topic echo` know the
# types of a teleoplog log:
#   mkdir -p ws/src && cp -r schemas/teleoplog_msgs ws/src/ && cd ws && colcon build
cmake_minimum_required(VERSION 3.8)
project(teleoplog_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Packet.msg"
  "msg/PredictorState.msg"
  "msg/ReferenceVector.msg"
  "msg/RobotStatus.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
