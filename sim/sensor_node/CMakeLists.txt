# One skeleton sensor's PC on DDS (docs/distributed.md): the UDP/JSON stream of a virtual Kinect in,
# rt/hybridcell/kinect<ID>/skeletons out.
add_executable(sensor_node sensor_node.cpp)
target_link_libraries(sensor_node PRIVATE hc_dds_common hc_hw_host hc_protocol_messages)
hc_target_options(sensor_node)
