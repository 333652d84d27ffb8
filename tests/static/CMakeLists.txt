# clang-tidy + cppcheck over protocol, safety_mcu and hw_adapters (scripts/static-analysis.sh);
# fails on any finding. Uses this build's compile_commands.json; results are cached per file.
add_test(NAME static_analysis
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/static-analysis.sh ${CMAKE_BINARY_DIR} 2)
set_tests_properties(static_analysis PROPERTIES LABELS "static" TIMEOUT 1800)

# docs/safety-case.md names the test behind every safety claim. safety_case_tests_exist fails,
# naming the row, when one of those tests no longer exists in this build's ctest (a ctest name,
# or a CppUTest Group.Name listed by -ln of a suite ctest runs); the second test feeds the check
# copies of the doc with a name altered and requires it to catch them. Full tree only: a
# HC_SAFETY_ONLY build lacks the host-side suites the case names. Under a second.
find_program(HC_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(HC_PYTHON3 AND NOT HC_SAFETY_ONLY)
  set(hc_safety_case_check ${HC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_safety_case.py
      ${PROJECT_SOURCE_DIR}/docs/safety-case.md --build-dir ${CMAKE_BINARY_DIR}
      --ctest ${CMAKE_CTEST_COMMAND})
  add_test(NAME safety_case_tests_exist COMMAND ${hc_safety_case_check})
  add_test(NAME safety_case_check_catches_a_missing_test COMMAND ${hc_safety_case_check} --self-test)
  set_tests_properties(safety_case_tests_exist safety_case_check_catches_a_missing_test
    PROPERTIES LABELS "static" TIMEOUT 60)
endif()

# Format of changed code (scripts/format-check.sh): the C++ lines changed since
# tests/static/format_base must be clang-formatted. Needs the git history (skipped without).
if(EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME changed_code_is_clang_formatted COMMAND ${PROJECT_SOURCE_DIR}/scripts/format-check.sh)
  set_tests_properties(changed_code_is_clang_formatted PROPERTIES LABELS "static" TIMEOUT 120
                       SKIP_RETURN_CODE 77)
endif()

# clang-tidy over planner_host's changed units against a checked-in baseline
# (scripts/static-analysis-host.sh, tests/static/clang-tidy-host-baseline.txt).
if(NOT HC_SAFETY_ONLY AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
  add_test(NAME planner_host_changes_add_no_clang_tidy_findings
           COMMAND ${PROJECT_SOURCE_DIR}/scripts/static-analysis-host.sh ${CMAKE_BINARY_DIR} 2)
  set_tests_properties(planner_host_changes_add_no_clang_tidy_findings PROPERTIES LABELS "static"
                       TIMEOUT 1800 SKIP_RETURN_CODE 77)
endif()
