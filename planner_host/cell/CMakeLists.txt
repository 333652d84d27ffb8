# The cell's decisions (issue 8): configuration, the decision core CellFlow, the zone tests, the
# event log and replay. No I/O threads, no server: the planner_host executable (planner_host/app)
# wires it to the tracker, the safety link, the robot and the display.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_library(hc_cell STATIC src/cell_config.cpp src/cell_plan.cpp src/cell_plan_build.cpp src/cell_flow.cpp
                           src/flow_human.cpp src/flow_robot.cpp src/flow_view.cpp src/zones.cpp
                           src/event_log.cpp)
target_include_directories(hc_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_cell PUBLIC hc_display_model hc_planning Eigen3::Eigen PRIVATE hc_safety_core nlohmann_json::nlohmann_json)
hc_target_options(hc_cell)
set_source_files_properties(src/cell_config.cpp src/cell_plan.cpp src/event_log.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The control points' decisions from scans (agreeing clean scans; planner_host/parts underneath).
add_library(hc_cell_points STATIC src/cp1_watch.cpp src/cp2_watch.cpp src/control_point_scan.cpp)
target_link_libraries(hc_cell_points PUBLIC hc_cell hc_parts_core)
hc_target_options(hc_cell_points)
