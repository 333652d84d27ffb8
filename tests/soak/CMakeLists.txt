# Ground-truth verification (sim/verify) and the soak of the safety chain.
hc_add_suite(NAME test_truth_log SOURCES test_truth_log.cpp LIBS hc_verify LABELS unit TIMEOUT 30)
hc_add_suite(NAME test_verify_safety SOURCES test_verify_safety.cpp LIBS hc_verify LABELS unit TIMEOUT 60)
target_compile_definitions(test_verify_safety PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# verify_safety and kuka_sim --trace as processes.
hc_add_suite(NAME test_verify_tool SOURCES test_verify_tool.cpp LIBS hc_verify LABELS integration TIMEOUT 60)
target_compile_definitions(test_verify_tool PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HC_BINARY_DIR="${CMAKE_BINARY_DIR}" HC_VERIFY_SAFETY="$<TARGET_FILE:verify_safety>"
  HC_KUKA_SIM="$<TARGET_FILE:kuka_sim>")
add_dependencies(test_verify_tool verify_safety kuka_sim)

# The safety chain (scripts/soak.sh) checked against the ground truth: 20 s in the integration
# label, and the soak proper (60 s) in the soak label.
foreach(chain IN ITEMS "test_safety_chain_truth;20;integration;180;5" "soak_safety_chain;60;soak;200;1")
  list(GET chain 0 name)
  list(GET chain 1 seconds)
  list(GET chain 2 label)
  list(GET chain 3 timeout)
  list(GET chain 4 link_errors)
  hc_add_suite(NAME ${name} SOURCES test_safety_chain.cpp LABELS ${label} TIMEOUT ${timeout})
  target_compile_definitions(${name} PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HC_BINARY_DIR="${CMAKE_BINARY_DIR}" HC_CHAIN_SECONDS="${seconds}" HC_CHAIN_NAME="${name}"
    HC_CHAIN_LINK_ERRORS="${link_errors}")
  add_dependencies(${name} kuka_sim safety_mcu track_humans sim_kinects verify_safety)
  if(label STREQUAL "integration")
    target_compile_definitions(${name} PRIVATE HC_CHAIN_MISCALIBRATED=1)
  endif()
endforeach()

# The soak of the whole cell (scripts/soak_cell.sh): one complete assembly with planner_host,
# about 4 min on 2 cores. It runs alone (RUN_SERIAL) so that its deadline check measures the
# cell, not a neighbouring suite; -DHC_CELL_SOAK_TEST=OFF skips it.
option(HC_CELL_SOAK_TEST "Register the soak of the whole cell" ON)
if(HC_CELL_SOAK_TEST AND TARGET planner_host AND TARGET sim_world)
  hc_add_suite(NAME soak_full_cell SOURCES test_cell_soak.cpp LABELS soak TIMEOUT 1200 NO_LEAK_CHECK)
  # FAULTs latched for overruns that the run may have: 1 in 2 of the first 4 full runs on the
  # 2-core VM (docs/reliability.md, "The whole cell"); the chain soak above tolerates none.
  set(HC_CELL_SOAK_OVERRUN_FAULTS 2 CACHE STRING "Overrun FAULTs soak_full_cell tolerates")
  target_compile_definitions(soak_full_cell PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HC_BINARY_DIR="${CMAKE_BINARY_DIR}" HC_CELL_SOAK_OVERRUN_FAULTS="${HC_CELL_SOAK_OVERRUN_FAULTS}")
  add_dependencies(soak_full_cell kuka_sim safety_mcu planner_host sim_world verify_safety)
  set_tests_properties(soak_full_cell PROPERTIES RUN_SERIAL TRUE)
endif()
