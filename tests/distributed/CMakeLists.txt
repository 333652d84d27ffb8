# Issue 25 §1: the perception side on DDS. distributed_dds_tests: the host's DDS input against real
# Cyclone participants and sensor_node processes (frames intact, bad samples refused, a killed or
# frozen node reported within the QoS bound and its person lost), and the spheres and the cell's
# state (joints, safety status, instruction, events) written for viewers; the control points'
# depth scans asked for and answered (test_dds_scan.cpp).
if(TARGET hc_dds_input AND TARGET sensor_node)
  hc_add_suite(NAME distributed_dds_tests
               SOURCES test_dds_input.cpp test_dds_spheres.cpp test_dds_cell.cpp test_dds_scan.cpp
               LIBS hc_dds_input hc_tracking hc_humans LABELS "distributed" TIMEOUT 60 NO_LEAK_CHECK)
  target_include_directories(distributed_dds_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/tracking)
  target_compile_definitions(distributed_dds_tests PRIVATE HC_SENSOR_NODE="$<TARGET_FILE:sensor_node>")
  add_dependencies(distributed_dds_tests sensor_node)
endif()

# distributed_netns: the same DDS side across network namespaces (one per sensor PC plus the
# host, veths to a bridge), after the same cell in one namespace: RMS against the local run, a
# killed node, a 200 ms offset, 5 % loss. Needs root (CAP_NET_ADMIN); elsewhere it reports SKIP
# (77). About 33 s.
if(TARGET hc_dds_input AND TARGET sensor_node AND TARGET hc_tracking_eval)
  add_executable(netns_probe netns_probe.cpp)
  target_link_libraries(netns_probe PRIVATE hc_dds_input hc_tracking_eval hc_tracking hc_humans)
  target_include_directories(netns_probe PRIVATE ${CMAKE_SOURCE_DIR}/tests/tracking)
  hc_target_options(netns_probe)
  add_test(NAME distributed_netns
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_test.sh $<TARGET_FILE:sensor_node>
                   $<TARGET_FILE:netns_probe>)
  set_tests_properties(distributed_netns PROPERTIES LABELS "distributed" TIMEOUT 120
                       SKIP_RETURN_CODE 77)
endif()
