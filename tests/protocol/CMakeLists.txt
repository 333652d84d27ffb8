hc_add_suite(NAME protocol_codec_tests SOURCES codec_test.cpp LIBS hc_protocol LABELS unit)
hc_add_suite(NAME protocol_checker_tests SOURCES checker_test.cpp LIBS hc_protocol LABELS unit)
hc_add_suite(NAME protocol_udp_tests SOURCES udp_test.cpp LIBS hc_protocol LABELS unit)
hc_add_suite(NAME protocol_loopback_tests SOURCES loopback_integration_test.cpp
             LABELS integration TIMEOUT 120)
target_compile_definitions(protocol_loopback_tests PRIVATE HC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(protocol_loopback_tests protocol_sender protocol_receiver)

# The decoder + checker fuzz target (protocol_fuzz) is registered with the others in tests/fuzz.

# docs/protocol.md's worked example against the encoder (the test reads the doc).
hc_add_suite(NAME protocol_doc_example_tests SOURCES doc_example_test.cpp LIBS hc_protocol
             LABELS unit)
target_compile_definitions(protocol_doc_example_tests PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The second implementation of docs/protocol.md (Python, Debian's standard library only) against
# a real safety_mcu and kuka_sim: the eight IEC 61784-3 error types and issue 18's defects 1-7,
# one `row` line each (and the JSON file below): docs/reliability.md "Issue 18 defects".
# RUN_SERIAL and the kuka_sim/safety_mcu resource, like the neighbouring cell tests: its bounds
# are timing bounds on the shared 2-core machine.
find_program(HC_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HC_PYTHON3 AND TARGET safety_mcu AND TARGET kuka_sim)
  add_test(NAME protocol_second_implementation_drives_safety_mcu
    COMMAND ${HC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/py/test_black_channel.py
      --safety-mcu $<TARGET_FILE:safety_mcu> --kuka-sim $<TARGET_FILE:kuka_sim>
      --source-dir ${PROJECT_SOURCE_DIR}
      --report ${CMAKE_CURRENT_BINARY_DIR}/black_channel_rows.json
      # Defect 6's row: safety_monitor_test's protocol-clock unit tests (tests/safety_mcu).
      "$<$<TARGET_EXISTS:safety_monitor_test>:--monitor-tests;$<TARGET_FILE:safety_monitor_test>>"
    COMMAND_EXPAND_LISTS)
  set_tests_properties(protocol_second_implementation_drives_safety_mcu PROPERTIES
    LABELS integration TIMEOUT 300 RUN_SERIAL TRUE RESOURCE_LOCK hc_cell_processes)
endif()
