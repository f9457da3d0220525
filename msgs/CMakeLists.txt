cmake_minimum_required(VERSION 3.8)
project(vehicle_sim_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav_msgs REQUIRED)

# Only the generators the project uses: C type supports and Python (rclpy). The C++
# generators and type supports are dropped from the registered rosidl extensions: they
# took two thirds of the build (about 2 min of a fresh set-up on 2 cores) and nothing here
# is C++. -DVEHICLE_SIM_INTERFACES_CPP=ON builds them too, for a C++ node of your own.
option(VEHICLE_SIM_INTERFACES_CPP "also generate the C++ interfaces" OFF)
if(NOT VEHICLE_SIM_INTERFACES_CPP)
  list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX "_cpp:")
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/DriverCommand.msg"
  "msg/TireState.msg"
  "msg/TireStates.msg"
  "msg/SuspensionCorner.msg"
  "msg/SuspensionState.msg"
  "msg/PowertrainState.msg"
  "msg/SteeringState.msg"
  "msg/DrivingTask.msg"
  DEPENDENCIES std_msgs geometry_msgs nav_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
