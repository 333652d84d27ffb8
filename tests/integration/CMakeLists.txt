# Issue 8 end to end: kuka_sim, safety_mcu, planner_host and sim_world as real processes, one test
# per scenario (each well under 3 min on 2 cores; `--start-after` keeps them short).
find_package(nlohmann_json REQUIRED)
# On by default (-DHC_CELL_SCENARIO_TESTS=OFF skips them): the CI failures that made them opt-in
# (a port race, CP1 without a reference before the first pick, kuka_sim's path-step hang) are
# fixed (docs/operation.md, "Status"). All four run since CP1 sees the whole bin.
option(HC_CELL_SCENARIO_TESTS "Register the end-to-end cell scenario tests" ON)
if(HC_CELL_SCENARIO_TESTS AND TARGET sim_world AND TARGET verify_safety AND TARGET planner_host)
  hc_add_suite(NAME cell_scenario_tests
    SOURCES test_cell_scenarios.cpp cell_run.cpp
    LIBS hc_display_test_net nlohmann_json::nlohmann_json
    LABELS integration TIMEOUT 900 NO_LEAK_CHECK)
  target_include_directories(cell_scenario_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests/display)
  target_compile_definitions(cell_scenario_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}"
                                                         HC_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(cell_scenario_tests planner_host sim_world verify_safety kuka_sim safety_mcu)
endif()
