# Ground-truth safety verification: the simulated human's true body (truth log), kuka_sim's
# trace, and verify_safety, which judges the robot's true motion against both after a run.
# It uses safety_mcu's robot description (geometry, kinematics) and nothing else of safety_mcu.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_library(hc_verify
  src/text_fields.cpp
  src/truth_log.cpp
  src/kuka_trace.cpp
  src/body_geometry.cpp
  src/braking_evidence.cpp
  src/safety_checks.cpp)
add_library(hybridcell::verify ALIAS hc_verify)
target_include_directories(hc_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_verify PUBLIC hc_humans hc_safety_core Eigen3::Eigen)
hc_target_options(hc_verify)

add_executable(verify_safety tools/verify_safety.cpp)
target_link_libraries(verify_safety PRIVATE hc_verify nlohmann_json::nlohmann_json)
hc_target_options(verify_safety)
set_source_files_properties(tools/verify_safety.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# sim_kinects --truth writes this library's truth log (target of sim/humans, linked from here
# so that sim/humans does not depend on the verifier's directory order).
if(TARGET sim_kinects)
  target_link_libraries(sim_kinects PRIVATE hc_verify)
endif()
