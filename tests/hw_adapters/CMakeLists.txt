hc_add_suite(NAME test_fieldbus_map SOURCES test_fieldbus_map.cpp LIBS hc_fieldbus LABELS unit)

hc_add_suite(NAME test_modbus_conformance
  SOURCES test_modbus_conformance.cpp
  LIBS hc_kuka_sim hc_fieldbus LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_modbus_conformance PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hc_add_suite(NAME test_modbus_link
  SOURCES test_modbus_link.cpp
  LIBS hc_kuka_sim hc_fieldbus LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_modbus_link PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hc_add_suite(NAME test_motion_channel
  SOURCES test_motion_channel.cpp
  LIBS hc_kuka_sim hc_motion_channel LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_motion_channel PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hc_add_suite(NAME test_modbus_peer
  SOURCES test_modbus_peer.cpp
  LIBS hc_kuka_sim hc_fieldbus LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_modbus_peer PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Motion clients that never read must cost the others nothing (issue 22 part 5).
hc_add_suite(NAME test_motion_slow_client
  SOURCES test_motion_slow_client.cpp
  LIBS hc_kuka_sim hc_motion_channel hc_fieldbus LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_motion_slow_client PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
