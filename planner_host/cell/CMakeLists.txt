# The cell (issue 8): configuration, the decision core CellFlow, the event log and replay, and
# the planner_host executable that runs the whole host in one process.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_library(hc_cell STATIC src/cell_config.cpp src/cell_plan.cpp src/cell_plan_build.cpp src/cell_flow.cpp
                           src/event_log.cpp)
target_include_directories(hc_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_cell PUBLIC hc_display hc_planning Eigen3::Eigen PRIVATE hc_safety_core nlohmann_json::nlohmann_json)
hc_target_options(hc_cell)
set_source_files_properties(src/cell_config.cpp src/cell_plan.cpp src/event_log.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)

# The control points' decisions from scans (agreeing clean scans; planner_host/parts underneath).
add_library(hc_cell_points STATIC src/cp1_watch.cpp src/cp2_watch.cpp src/control_point_scan.cpp)
target_link_libraries(hc_cell_points PUBLIC hc_cell hc_parts_core)
hc_target_options(hc_cell_points)

# planner_host: the host as one process (threads: display I/O, tracking, safety link receive,
# control-point scans, robot driver; CellFlow on the main thread).
add_executable(planner_host app/main.cpp app/host.cpp app/safety_link.cpp app/scan_client.cpp
                            app/parts_station.cpp app/robot_driver.cpp)
target_include_directories(planner_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/app)
target_link_libraries(planner_host PRIVATE hc_cell hc_cell_points hc_tracking hc_parts_pcl hc_motion hc_motion_channel hc_protocol
                                           hc_planning hc_model nlohmann_json::nlohmann_json)
target_compile_definitions(planner_host PRIVATE HC_DISPLAY_WEB_ROOT="${HC_DISPLAY_WEB_ROOT}")
hc_target_options(planner_host)
set_source_files_properties(app/host.cpp app/parts_station.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
