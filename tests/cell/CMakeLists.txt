# The cell's decision core, configuration and replay, and the in-process tracking loop planner_host
# runs (no processes; the scenarios with the real processes are in tests/integration).
find_package(nlohmann_json REQUIRED)
hc_add_suite(NAME cell_flow_tests
  SOURCES test_cell_flow.cpp test_cell_config.cpp test_replay.cpp
  LIBS hc_cell nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 60)
target_compile_definitions(cell_flow_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")

# NO_LEAK_CHECK: the tracker thread allocates (std::function, sockets) while the test thread does.
hc_add_suite(NAME cell_live_tracker_tests
  SOURCES test_live_tracker.cpp
  LIBS hc_tracking
  LABELS unit TIMEOUT 60 NO_LEAK_CHECK)
target_compile_definitions(cell_live_tracker_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")

# The control points' decisions on rendered scans of the simulated cell (sim/world) and on
# synthetic clusters. NO_LEAK_CHECK: PCL and assimp keep static allocations.
hc_add_suite(NAME cell_control_point_tests
  SOURCES test_control_points.cpp
  LIBS hc_cell_points hc_world hc_parts_pcl
  LABELS unit TIMEOUT 600 NO_LEAK_CHECK)  # ~30 s; under ASan about 4x
target_compile_definitions(cell_control_point_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")
