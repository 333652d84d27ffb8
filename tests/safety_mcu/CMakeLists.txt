hc_add_suite(NAME safety_model_test
  SOURCES test_robot_model.cpp test_kinematics.cpp test_stopping_data.cpp
  LIBS hc_safety_core
  LABELS unit)
target_compile_definitions(safety_model_test PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

find_package(fcl REQUIRED)
hc_add_suite(NAME safety_geometry_test
  SOURCES test_geometry_fcl.cpp
  LIBS hc_safety_core fcl
  LABELS unit)

# Test-double robot link and scenes; the double lives only here.
add_library(hc_safety_test_support STATIC test_support.cpp)
target_include_directories(hc_safety_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_safety_test_support PUBLIC hc_safety_core hc_fieldbus)
target_compile_definitions(hc_safety_test_support PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
hc_target_options(hc_safety_test_support)

hc_add_suite(NAME safety_monitor_test
  SOURCES test_monitor.cpp test_human_data.cpp test_robot_checks.cpp test_speed_scaling.cpp
  LIBS hc_safety_test_support
  LABELS unit)

hc_add_suite(NAME safety_rollout_test
  SOURCES test_rollout.cpp test_property.cpp
  LIBS hc_safety_test_support
  LABELS unit)

hc_add_suite(NAME safety_cycle_test
  SOURCES test_cycle.cpp
  LIBS hc_safety_test_support hc_safety_app
  LABELS unit)

hc_add_suite(NAME safety_app_test
  SOURCES test_app.cpp test_config_check.cpp test_control_socket.cpp test_sd_notify.cpp
  LIBS hc_safety_app hc_test_alloc
  LABELS unit
  TIMEOUT 120)
target_compile_definitions(safety_app_test PRIVATE HC_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  HC_SAFETY_MCU_EXE="$<TARGET_FILE:safety_mcu>")
add_dependencies(safety_app_test safety_mcu)
