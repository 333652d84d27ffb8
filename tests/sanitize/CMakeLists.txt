# The safety-relevant components rebuilt under AddressSanitizer + UBSan and under ThreadSanitizer
# (-DHC_TSAN_TEST=OFF leaves TSan out), with their suites run there; CI runs both with the rest.
# Why TSan runs at HC_TIMING_SLACK=10: docs/static-analysis.md "ThreadSanitizer".
# With -DHC_SANITIZE_HOST_TEST=ON also the full tree under ASan + UBSan and planner_host's unit
# suites (run_variant.sh ... asan host). Costs and results: docs/static-analysis.md "Sanitizers".
if(HC_SANITIZER_TESTS AND NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME sanitize_asan_safety
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-asan asan)
  set_tests_properties(sanitize_asan_safety PROPERTIES LABELS "sanitize" TIMEOUT 2400 RUN_SERIAL ON)
endif()
if(HC_SANITIZER_TESTS AND HC_TSAN_TEST AND NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME sanitize_tsan_safety
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-tsan tsan)
  # Cold: 99 s on an idle 2-core machine (46 min once beside other builds at load 11); warm 20-25 s.
  set_tests_properties(sanitize_tsan_safety PROPERTIES LABELS "sanitize" TIMEOUT 2400 RUN_SERIAL ON
                       ENVIRONMENT HC_TIMING_SLACK=10)
endif()
# The full tree (planner_host with PCL, OMPL, FCL) under ASan + UBSan, its unit suites run there.
# Opt-in: a second full build (cold: hours on a shared 2-core machine) on top of CI's own.
if(HC_SANITIZER_TESTS AND HC_SANITIZE_HOST_TEST AND NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME sanitize_asan_host
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-asan-host asan host)
  set_tests_properties(sanitize_asan_host PROPERTIES LABELS "sanitize;slow" TIMEOUT 7200 RUN_SERIAL ON)
endif()
# The same build folder, the planner_host side's integration suites and the whole cell and the
# safety chain as sanitized processes (run_variant.sh ... asan integration).
if(HC_SANITIZER_TESTS AND HC_SANITIZE_HOST_TEST AND NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME sanitize_asan_integration
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-asan-host asan integration)
  set_tests_properties(sanitize_asan_integration PROPERTIES LABELS "sanitize;slow" TIMEOUT 7200 RUN_SERIAL ON)
endif()
# ThreadSanitizer on the full tree, both host scopes in one build folder (run_variant.sh ... tsan
# host|integration). Opt-in with both options: a third full build. 2026-12-23: 178 compiles in
# 7 min cold on an idle 2-core machine, the unit scope 257 s, the integration scope 3.7 min.
if(HC_SANITIZER_TESTS AND HC_TSAN_TEST AND HC_SANITIZE_HOST_TEST AND NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME sanitize_tsan_host
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-tsan-host tsan host)
  add_test(NAME sanitize_tsan_integration
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_variant.sh ${CMAKE_SOURCE_DIR}
                   ${CMAKE_BINARY_DIR}/variant-tsan-host tsan integration)
  set_tests_properties(sanitize_tsan_host sanitize_tsan_integration
                       PROPERTIES LABELS "sanitize;slow" TIMEOUT 7200 RUN_SERIAL ON)
endif()
# The planted faults run_variant.sh checks each sanitized build against before its suites run.
if(HC_SANITIZE OR HC_SANITIZE_THREAD)
  find_package(Threads REQUIRED)
  add_executable(sanitizer_canary sanitizer_canary.cpp)
  hc_target_options(sanitizer_canary)
  target_link_libraries(sanitizer_canary PRIVATE Threads::Threads)
endif()
