# The cell's decision core, configuration and replay (no processes; see tests/integration).
find_package(nlohmann_json REQUIRED)
hc_add_suite(NAME cell_flow_tests
  SOURCES test_cell_flow.cpp test_cell_config.cpp test_replay.cpp
  LIBS hc_cell nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 60)
target_compile_definitions(cell_flow_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")
