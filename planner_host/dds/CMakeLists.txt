# The host's DDS input (docs/distributed.md): skeleton frames from sensor_node processes on
# rt/hybridcell/kinect<ID>/skeletons into LiveTracker's UDP entry point, with sensor health from
# the readers' deadline and liveliness status; and the fused spheres and the cell's state (joints,
# safety status, instruction, event-log lines) out, for viewers.
add_library(hc_dds_input STATIC src/dds_skeleton_input.cpp src/clock_estimator.cpp
                                src/dds_spheres_output.cpp src/dds_cell_output.cpp)
target_include_directories(hc_dds_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_dds_input PUBLIC hc_dds_common PRIVATE hc_hw_host hc_protocol_messages)
# The control points' depth scans (dds_scan_source.hpp).
target_sources(hc_dds_input PRIVATE src/dds_scan_source.cpp)
hc_target_options(hc_dds_input)
