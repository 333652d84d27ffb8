# Robot motion (planner_host/motion): layout loading, timing, RobotPlan windows (unit) and
# transfer planning on the jet-engine cell, run through kuka_sim's controller model.
hc_add_suite(NAME motion_unit_test SOURCES test_layout.cpp test_timing.cpp test_plan_window.cpp
             test_person_clearance.cpp
             LIBS hc_motion LABELS unit NO_LEAK_CHECK TIMEOUT 60)
hc_add_suite(NAME motion_planning_test SOURCES test_transfer.cpp test_controller_tracking.cpp
             test_jobs_fit_kuka.cpp
             LIBS hc_motion hc_kuka_sim LABELS unit NO_LEAK_CHECK TIMEOUT 120)
foreach(t motion_unit_test motion_planning_test)
  target_compile_definitions(${t} PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
