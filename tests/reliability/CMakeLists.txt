# Fault table and security checks of issue 9 (docs/reliability.md): the cell's real processes
# over loopback, faults injected by udp_impair, kuka_sim and signals. RUN_SERIAL: the bounds are
# timing bounds, measured best without other suites competing for the two cores.
add_library(hc_reliability_rig STATIC cell_rig.cpp row_checks.cpp)
target_include_directories(hc_reliability_rig PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/tests/common)
target_link_libraries(hc_reliability_rig PUBLIC hc_protocol hc_motion_channel hc_test_fake_host)
target_compile_definitions(hc_reliability_rig PUBLIC HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HC_BIN_DIR="${CMAKE_BINARY_DIR}/bin" HC_KUKA_SIM="$<TARGET_FILE:kuka_sim>"
  HC_SAFETY_MCU="$<TARGET_FILE:safety_mcu>")
hc_target_options(hc_reliability_rig)

function(hc_reliability_suite name)
  hc_add_suite(NAME ${name} SOURCES ${ARGN} LIBS hc_reliability_rig LABELS reliability
    TIMEOUT 240 NO_LEAK_CHECK)
  add_dependencies(${name} kuka_sim safety_mcu udp_impair)
  set_tests_properties(${name} PROPERTIES RUN_SERIAL TRUE)
endfunction()

hc_reliability_suite(reliability_channel test_channel_faults.cpp)
hc_reliability_suite(reliability_robot test_robot_faults.cpp)
# kuka_sim's behaviour faults against safety_mcu's stop-effect monitor and speed cross-check.
hc_reliability_suite(reliability_stop_effect test_stop_effect.cpp)
if(TARGET track_humans AND TARGET sim_kinects)
  hc_reliability_suite(reliability_host test_host_faults.cpp)
  add_dependencies(reliability_host track_humans sim_kinects)
endif()
hc_reliability_suite(reliability_security test_security.cpp)
target_link_libraries(reliability_security PRIVATE hc_fieldbus)
# The host rows with planner_host in the whole cell (scripts/demo_full_cell.sh), one assembly.
if(TARGET planner_host AND TARGET sim_world AND TARGET verify_safety)
  hc_reliability_suite(reliability_cell_host test_cell_host_faults.cpp)
  add_dependencies(reliability_cell_host planner_host sim_world verify_safety)
  set_tests_properties(reliability_cell_host PROPERTIES TIMEOUT 600)
endif()
