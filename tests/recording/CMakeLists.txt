# Issue 25 §2: the MCAP recordings. recording_tests: the writer's layout and failure paths on
# the bytes; mcap_reference_reader: the reference reader (@mcap/core from npm) reads a fixture
# file and a short whole-cell session, and the session's decisions replay from the MCAP file.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)
hc_add_suite(NAME recording_tests SOURCES test_mcap_writer.cpp LIBS hc_recording ZLIB::ZLIB LABELS recording TIMEOUT 60)

add_executable(mcap_fixture mcap_fixture.cpp)
target_link_libraries(mcap_fixture PRIVATE hc_recording nlohmann_json::nlohmann_json)
hc_target_options(mcap_fixture)
set_target_properties(mcap_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin/tests)

if(TARGET planner_host AND TARGET sim_world AND TARGET verify_safety)
  add_test(NAME mcap_reference_reader
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_mcap_checks.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties(mcap_reference_reader PROPERTIES LABELS "recording;integration" TIMEOUT 240
                                                        SKIP_RETURN_CODE 77)
endif()
