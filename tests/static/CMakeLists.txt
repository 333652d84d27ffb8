# clang-tidy + cppcheck over protocol, safety_mcu and hw_adapters (scripts/static-analysis.sh);
# fails on any finding. Uses this build's compile_commands.json; results are cached per file.
add_test(NAME static_analysis
         COMMAND ${CMAKE_SOURCE_DIR}/scripts/static-analysis.sh ${CMAKE_BINARY_DIR} 2)
set_tests_properties(static_analysis PROPERTIES LABELS "static" TIMEOUT 1800)
