# Ground-truth verification (sim/verify) and the soak of the safety chain.
hc_add_suite(NAME test_truth_log SOURCES test_truth_log.cpp LIBS hc_verify LABELS unit TIMEOUT 30)
hc_add_suite(NAME test_verify_safety SOURCES test_verify_safety.cpp LIBS hc_verify LABELS unit TIMEOUT 60)
target_compile_definitions(test_verify_safety PRIVATE HC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
