# Simulated humans: BVH mocap clips retargeted to the Kinect layout, scripted cell workers,
# virtual Kinect body trackers.
find_package(Eigen3 REQUIRED NO_MODULE)

add_library(hc_humans
  src/bvh.cpp
  src/retarget.cpp
  src/performer.cpp
  src/virtual_kinect.cpp
  src/scene.cpp
  src/cell_script.cpp
  src/worker_body.cpp)
add_library(hybridcell::humans ALIAS hc_humans)
target_include_directories(hc_humans PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_humans PUBLIC hc_hw_host Eigen3::Eigen)
hc_target_options(hc_humans)

find_package(nlohmann_json REQUIRED)
add_executable(sim_kinects tools/sim_kinects.cpp)
target_link_libraries(sim_kinects PRIVATE hc_humans nlohmann_json::nlohmann_json)
hc_target_options(sim_kinects)
set_source_files_properties(tools/sim_kinects.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
