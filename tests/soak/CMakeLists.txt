# Ground-truth verification (sim/verify) and the soak of the safety chain.
hc_add_suite(NAME test_truth_log SOURCES test_truth_log.cpp LIBS hc_verify LABELS unit TIMEOUT 30)
