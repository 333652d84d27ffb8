# Issue 8 end to end: kuka_sim, safety_mcu, planner_host and sim_world as real processes, one test
# per scenario (each well under 3 min on 2 cores; `--start-after` keeps them short).
find_package(nlohmann_json REQUIRED)
# On by default (-DHC_CELL_SCENARIO_TESTS=OFF skips them): the CI failures that made them opt-in
# (a port race, CP1 without a reference before the first pick, kuka_sim's path-step hang) are
# fixed (docs/operation.md, "Status"). All four run since CP1 sees the whole bin.
option(HC_CELL_SCENARIO_TESTS "Register the end-to-end cell scenario tests" ON)

# hc_cell_run_suite(NAME SOURCE [LIBS...]): a suite that runs the whole cell (cell_run.cpp).
function(hc_cell_run_suite name source)
  hc_add_suite(NAME ${name}
    SOURCES ${source} cell_run.cpp
    LIBS ${ARGN} hc_display_test_net nlohmann_json::nlohmann_json
    LABELS integration TIMEOUT 900 NO_LEAK_CHECK)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/display)
  target_compile_definitions(${name} PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}"
                                             HC_BUILD_DIR="${CMAKE_BINARY_DIR}")
  add_dependencies(${name} planner_host sim_world verify_safety kuka_sim safety_mcu)
endfunction()

if(HC_CELL_SCENARIO_TESTS AND TARGET sim_world AND TARGET verify_safety AND TARGET planner_host)
  hc_cell_run_suite(cell_scenario_tests test_cell_scenarios.cpp)
  # Issue 22, part 3: the hardware configuration end to end, every human confirmation a tap on
  # the display in headless Chromium (test_hw_path.cpp); one complete assembly, 5-8 min on 2 cores.
  hc_cell_run_suite(hw_path_display_confirmations test_hw_path.cpp hc_display_test_browser)
  # Issue 25: the cell with its Kinects on sensor PCs, over Cyclone DDS (test_cell_dds.cpp);
  # about 80 s on 2 cores.
  if(TARGET sensor_node)
    hc_cell_run_suite(cell_over_dds test_cell_dds.cpp)
    add_dependencies(cell_over_dds sensor_node)
    set_property(TEST cell_over_dds APPEND PROPERTY LABELS distributed)
  endif()
endif()
