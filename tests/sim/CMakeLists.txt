hc_add_suite(NAME test_controller_model SOURCES test_controller_model.cpp
  LIBS hc_kuka_sim LABELS unit NO_LEAK_CHECK)
target_compile_definitions(test_controller_model PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

hc_add_suite(NAME test_kuka_sim_mbpoll SOURCES test_kuka_sim_mbpoll.cpp
  LIBS hc_fieldbus LABELS integration TIMEOUT 120)
target_compile_definitions(test_kuka_sim_mbpoll PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HC_KUKA_SIM="$<TARGET_FILE:kuka_sim>")
add_dependencies(test_kuka_sim_mbpoll kuka_sim)

# safety_mcu + kuka_sim as processes (needs the safety_mcu executable and its protocol).
if(TARGET safety_mcu)
  hc_add_suite(NAME test_e2e_safety_mcu SOURCES test_e2e_safety_mcu.cpp
    LIBS hc_fieldbus hc_motion_channel hc_protocol hc_test_fake_host LABELS integration TIMEOUT 300
    NO_LEAK_CHECK)
  target_compile_definitions(test_e2e_safety_mcu PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HC_KUKA_SIM="$<TARGET_FILE:kuka_sim>" HC_SAFETY_MCU="$<TARGET_FILE:safety_mcu>")
  add_dependencies(test_e2e_safety_mcu kuka_sim safety_mcu)
endif()

# kuka_sim's true stop (worn brakes) against safety_mcu's roll-out: both libraries in-process.
hc_add_suite(NAME test_braking_property SOURCES test_braking_property.cpp
  LIBS hc_kuka_sim LABELS unit NO_LEAK_CHECK)
target_compile_definitions(test_braking_property PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# kuka_sim's controller behaviour faults (ignore_stop2, no_brake, slow_brake, qd_zero,
# freeze_state), driven with injected time.
hc_add_suite(NAME test_controller_behaviour_faults SOURCES test_controller_behaviour_faults.cpp
  LIBS hc_kuka_sim LABELS unit NO_LEAK_CHECK)
target_compile_definitions(test_controller_behaviour_faults PRIVATE
  HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The same faults requested over kuka_sim's motion channel (in-process KukaSim on loopback).
hc_add_suite(NAME test_kuka_sim_behaviour_faults SOURCES test_kuka_sim_behaviour_faults.cpp
  LIBS hc_kuka_sim LABELS integration TIMEOUT 60 NO_LEAK_CHECK)
target_compile_definitions(test_kuka_sim_behaviour_faults PRIVATE
  HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The controller package (kuka/) against the codec, and kuka_sim reading its EthernetKRL file.
hc_add_suite(NAME test_kuka_package SOURCES test_kuka_package.cpp
  LIBS hc_kuka_sim LABELS unit TIMEOUT 60 NO_LEAK_CHECK)
target_compile_definitions(test_kuka_package PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  HC_KUKA_SIM="$<TARGET_FILE:kuka_sim>")
add_dependencies(test_kuka_package kuka_sim)
