# planner_host: the host as one process. Loads the assembly once and wires tracking, the cell's
# decisions, the safety link, the control-point scans, the robot driver, the display and the Done
# button (threads: display I/O, the button's Modbus poll, tracking, safety link receive,
# control-point scans, robot driver; CellFlow on the main thread). One function per input source
# (host.cpp).
find_package(nlohmann_json REQUIRED)

# The scan channel's client, also for scan_node (sim/scan_node, the depth node over DDS).
add_library(hc_scan_client STATIC scan_client.cpp)
target_include_directories(hc_scan_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_scan_client PUBLIC hc_parts_pcl)
hc_target_options(hc_scan_client)

add_executable(planner_host main.cpp config_check.cpp host.cpp safety_link.cpp parts_station.cpp
                            robot_driver.cpp)
target_include_directories(planner_host PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(planner_host PRIVATE hc_scan_client hc_display hc_confirm_button hc_cell hc_cell_points hc_tracking hc_recording hc_dds_input hc_parts_pcl
                                           hc_motion hc_motion_channel hc_protocol hc_planning
                                           hc_model nlohmann_json::nlohmann_json)
target_compile_definitions(planner_host PRIVATE HC_DISPLAY_WEB_ROOT="${HC_DISPLAY_WEB_ROOT}")
hc_target_options(planner_host)
set_source_files_properties(host.cpp parts_station.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
