# The simulated world around planner_host (issue 8): the worker who reads the display, the parts,
# the skeleton Kinects, the control-point depth sensors behind the scan channel, ground truth.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Beast and Asio are header-only
find_package(Threads REQUIRED)

add_library(hc_world STATIC
  src/world_config.cpp src/parts_world.cpp src/scan_scene.cpp src/scan_server.cpp
  src/display_view.cpp src/display_client.cpp src/reactive_worker.cpp src/worker_mind.cpp
  src/skeleton_stream.cpp)
add_library(hybridcell::world ALIAS hc_world)
target_include_directories(hc_world PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_world PUBLIC hc_humans hc_scanner hc_parts_core hc_verify hc_hw_host Eigen3::Eigen
                      PRIVATE nlohmann_json::nlohmann_json Boost::headers Threads::Threads)
hc_target_options(hc_world)
# g++ 12 reports false "potential null pointer dereference" inside inlined nlohmann/json and Asio code.
set_source_files_properties(src/world_config.cpp src/parts_world.cpp src/display_view.cpp src/display_client.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

add_executable(sim_world src/sim_world_main.cpp)
target_link_libraries(sim_world PRIVATE hc_world)
hc_target_options(sim_world)
