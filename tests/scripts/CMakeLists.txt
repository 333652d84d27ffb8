# The scripts' own logic where a wrong answer would go unnoticed (each prints one ok/FAIL line
# per case).
add_test(NAME script_quiet_cpu COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_quiet_cpu.sh)
set_tests_properties(script_quiet_cpu PROPERTIES LABELS "unit" TIMEOUT 30)
