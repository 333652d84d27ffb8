# Human tracking: skeleton inputs (hw_adapters/host), simulated humans (sim/humans), fusion and
# spheres (planner_host/tracking).
hc_add_suite(NAME tracking_stream_tests SOURCES test_skeleton_stream.cpp
             LIBS hc_hw_host LABELS unit NO_LEAK_CHECK)
hc_add_suite(NAME tracking_humans_tests SOURCES test_bvh.cpp test_virtual_kinect.cpp test_cell_script.cpp
             LIBS hc_humans LABELS unit NO_LEAK_CHECK)
hc_add_suite(NAME tracking_filter_tests SOURCES test_joint_filter.cpp test_joint_imm.cpp test_calibration.cpp
             LIBS hc_tracking LABELS unit)
hc_add_suite(NAME tracking_fusion_tests SOURCES test_fusion.cpp test_frozen_sensor.cpp test_spheres.cpp
             test_uncertainty.cpp
             LIBS hc_tracking_eval LABELS unit NO_LEAK_CHECK)
target_compile_definitions(tracking_filter_tests PRIVATE
  HC_TRACKING_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../config/tracking")

hc_add_suite(NAME tracking_end_to_end_tests SOURCES test_end_to_end.cpp
             LIBS hc_protocol LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(tracking_end_to_end_tests PRIVATE HC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(tracking_end_to_end_tests track_humans sim_kinects)

# With CppUTest's leak-check overloads on, so allocations on the per-frame path are counted.
hc_add_suite(NAME tracking_allocation_tests SOURCES test_no_allocation.cpp
             LIBS hc_tracking_eval LABELS unit)

hc_add_suite(NAME tracking_depth_tests SOURCES test_depth_camera.cpp
             LIBS hc_hw_depth LABELS unit NO_LEAK_CHECK)

# Extrinsic calibration from people, its knocked-sensor check and what the live loop does with a
# knock (simulated cells, ~30 s; LiveKnockCheck sends 11 s of frames in real time).
hc_add_suite(NAME tracking_calibration_tests SOURCES test_extrinsic_calibration.cpp test_calibration_monitor.cpp
             test_knock_guard.cpp test_knock_live.cpp
             LIBS hc_tracking_eval LABELS unit NO_LEAK_CHECK)
hc_add_suite(NAME tracking_calibrate_tool_tests SOURCES test_calibrate_tool.cpp
             LIBS hc_tracking_eval hc_hw_host LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(tracking_calibrate_tool_tests PRIVATE HC_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(tracking_calibrate_tool_tests calibrate_sensors)
hc_add_suite(NAME tracking_import_tests SOURCES test_body_tracking_import.cpp
             LIBS hc_tracking LABELS unit NO_LEAK_CHECK)
target_compile_definitions(tracking_import_tests PRIVATE
  HC_TRACKING_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../data/tracking")
