# Human tracking: multi-sensor skeleton fusion and the sphere model.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_library(hc_tracking
  src/calibration.cpp
  src/joint_filter.cpp
  src/joint_imm.cpp
  src/fusion.cpp
  src/residual_uncertainty.cpp
  src/sphere_model.cpp
  src/tracking_config.cpp
  src/sphere_tracker.cpp
  src/live_tracker.cpp
  src/joint_matches.cpp
  src/extrinsic_pairs.cpp
  src/extrinsic_calibration.cpp
  src/calibration_monitor.cpp
  src/knock_guard.cpp
  src/body_tracking_import.cpp)
add_library(hybridcell::tracking ALIAS hc_tracking)
target_include_directories(hc_tracking PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_tracking PUBLIC hc_protocol hc_hw_host Eigen3::Eigen Threads::Threads
                                  PRIVATE nlohmann_json::nlohmann_json)
hc_target_options(hc_tracking)
# g++ 12 reports a false "potential null pointer dereference" inside nlohmann/json's inlined code.
set_source_files_properties(src/calibration.cpp src/tracking_config.cpp src/body_tracking_import.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# Scoring against simulated ground truth, for the benchmark and the tests only: its own folder
# and include directory, so that no header of the production target includes the simulator.
add_subdirectory(eval)

add_subdirectory(tools)
