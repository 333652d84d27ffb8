find_package(Eigen3 REQUIRED NO_MODULE)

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
  src/safety_monitor.cpp)
add_library(hybridcell::safety_core ALIAS hc_safety_core)
target_include_directories(hc_safety_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_safety_core PUBLIC Eigen3::Eigen hc_protocol)
hc_target_options(hc_safety_core)
