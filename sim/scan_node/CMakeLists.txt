# One control point's depth-sensor PC on DDS (docs/distributed.md): the scan channel of sim_world
# (TCP, scan_client.hpp) in, rt/hybridcell/<cp>/depth_scans out, on the host's requests.
add_executable(scan_node scan_node.cpp)
target_link_libraries(scan_node PRIVATE hc_dds_common hc_scan_client)
hc_target_options(scan_node)
