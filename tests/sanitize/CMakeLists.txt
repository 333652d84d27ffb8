# The safety-relevant components rebuilt under AddressSanitizer + UBSan (and, with
# -DHC_TSAN_TEST=ON, ThreadSanitizer), with their suites run there. CI runs the ASan variant with
# the rest; why TSan stays opt-in: docs/static-analysis.md "Sanitizers".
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
  set_tests_properties(sanitize_tsan_safety PROPERTIES LABELS "sanitize;slow" TIMEOUT 2400 RUN_SERIAL ON)
endif()
