# Ground-truth safety verification: the simulated human's true body (truth log), kuka_sim's
# trace, and verify_safety, which checks the robot's braking against both after a run.
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(hc_verify
  src/text_fields.cpp
  src/truth_log.cpp)
add_library(hybridcell::verify ALIAS hc_verify)
target_include_directories(hc_verify PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_verify PUBLIC hc_humans hc_safety_core Eigen3::Eigen)
hc_target_options(hc_verify)

# sim_kinects --truth writes this library's truth log (target of sim/humans, linked from here
# so that sim/humans does not depend on the verifier's directory order).
if(TARGET sim_kinects)
  target_link_libraries(sim_kinects PRIVATE hc_verify)
endif()
