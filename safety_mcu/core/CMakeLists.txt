find_package(Eigen3 REQUIRED NO_MODULE)

# The plain types exchanged with the robot controller (robot_io.hpp: RobotState, StopCommand
# and their enums), header-only, so that the fieldbus links and the motion channel speak them
# without linking the safety core. robot_io.hpp includes only <array> and <cstdint>, and it is
# this target's whole contract: the folder it puts on the include path also holds the core's
# other headers, which need hc_safety_core (Eigen, the protocol's message types, its sources).
add_library(hc_robot_io INTERFACE)
add_library(hybridcell::robot_io ALIAS hc_robot_io)
target_include_directories(hc_robot_io INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(hc_robot_io INTERFACE cxx_std_17)  # inline constexpr

# Platform-free safety core: robot model, kinematics, geometry, roll-out, separation, state machine.
# Eigen and protocol message types only; no sockets, clocks or buses.
add_library(hc_safety_core STATIC
  src/kv_text.cpp
  src/stopping_data.cpp
  src/robot_model.cpp
  src/kinematics.cpp
  src/geometry.cpp
  src/rollout.cpp
  src/separation.cpp
  src/body_plausibility.cpp
  src/robot_checks.cpp
  src/rate_bound.cpp
  src/speed_scaling.cpp
  src/safety_monitor.cpp)
add_library(hybridcell::safety_core ALIAS hc_safety_core)
target_include_directories(hc_safety_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_safety_core PUBLIC Eigen3::Eigen hc_robot_io hc_protocol_messages)
hc_target_options(hc_safety_core)
