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
