# The simulated world (sim/world). Suites link assimp (part meshes) and run threads that
# allocate, so the leak checker stays off (see tests/display for the reason).
set(world_defs HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hc_add_suite(NAME world_tests
  SOURCES test_display_view.cpp test_parts_world.cpp test_skeleton_stream.cpp
  LIBS hc_world LABELS unit NO_LEAK_CHECK TIMEOUT 120)
target_compile_definitions(world_tests PRIVATE ${world_defs})

hc_add_suite(NAME world_scan_tests
  SOURCES test_scan_server.cpp
  LIBS hc_world hc_parts_pcl LABELS integration NO_LEAK_CHECK TIMEOUT 240)
target_compile_definitions(world_scan_tests PRIVATE ${world_defs})

if(TARGET hc_display)
  hc_add_suite(NAME world_worker_tests
    SOURCES test_worker.cpp
    LIBS hc_world hc_display LABELS integration NO_LEAK_CHECK TIMEOUT 180)
  target_compile_definitions(world_worker_tests PRIVATE ${world_defs} HC_DISPLAY_WEB_ROOT="${HC_DISPLAY_WEB_ROOT}")
endif()

hc_add_suite(NAME world_process_tests
  SOURCES test_sim_world.cpp
  LIBS hc_verify hc_hw_host LABELS integration NO_LEAK_CHECK TIMEOUT 120)
target_compile_definitions(world_process_tests PRIVATE ${world_defs} HC_SIM_WORLD="$<TARGET_FILE:sim_world>")
add_dependencies(world_process_tests sim_world)
