# The assembly model (planner_host/model): the manifest parser's and the mesh loader's error
# values, on small files written by the tests and on the shipped jet engine. NO_LEAK_CHECK:
# assimp keeps static allocations.
hc_add_suite(NAME model_tests
  SOURCES test_mesh.cpp test_manifest.cpp test_geometry_check.cpp
  LIBS hc_model
  LABELS unit NO_LEAK_CHECK TIMEOUT 60)
target_compile_definitions(model_tests PRIVATE HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")
