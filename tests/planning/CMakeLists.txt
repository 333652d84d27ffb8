set(HC_JET_ENGINE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../../data/jet_engine)

hc_add_suite(NAME planning_model_test SOURCES model_test.cpp similarity_test.cpp
             LIBS hc_planning hc_jet_engine LABELS unit NO_LEAK_CHECK TIMEOUT 120)
hc_add_suite(NAME planning_removal_test SOURCES removal_test.cpp oracle_test.cpp geometry_test.cpp
             LIBS hc_planning LABELS unit NO_LEAK_CHECK TIMEOUT 120)
hc_add_suite(NAME planning_jet_engine_test SOURCES jet_engine_test.cpp instructions_test.cpp
             LIBS hc_planning LABELS integration NO_LEAK_CHECK TIMEOUT 300)
hc_add_suite(NAME planning_synthetic_test SOURCES synthetic_test.cpp gravity_test.cpp
             LIBS hc_planning LABELS integration NO_LEAK_CHECK TIMEOUT 300)
# The alpha 1.5 puzzle with the default removal settings (issue 23; about 10-40 s loaded).
hc_add_suite(NAME planning_puzzle_test SOURCES puzzle_test.cpp
             LIBS hc_planning LABELS integration NO_LEAK_CHECK TIMEOUT 150)
target_compile_definitions(planning_puzzle_test PRIVATE
                           HC_PUZZLES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../data/puzzles")
foreach(t planning_model_test planning_jet_engine_test)
  target_compile_definitions(${t} PRIVATE HC_JET_ENGINE_DIR="${HC_JET_ENGINE_DIR}")
endforeach()

# The CLI on the shipped model and on a broken manifest (clear message, exit 1).
add_test(NAME planning_cli_jet_engine COMMAND plan_assembly ${HC_JET_ENGINE_DIR}/manifest.json --json --quiet)
set_tests_properties(planning_cli_jet_engine PROPERTIES LABELS integration TIMEOUT 120
  PASS_REGULAR_EXPRESSION "\"status\":\"complete\".*\"sequence\":\\[\"FRONT SHROUD SAFETY\",\"MAIN FAN\",\"SHROUD\",\"FRONT SHAFT\",\"FIRST COMPRESSOR\"")
add_test(NAME planning_cli_bad_manifest COMMAND plan_assembly ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
set_tests_properties(planning_cli_bad_manifest PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "plan_assembly: .*not valid JSON")
# Refused geometry is reported in --json too, naming the part and the file (issue 23).
add_test(NAME planning_cli_part_inside_another
         COMMAND plan_assembly ${CMAKE_CURRENT_SOURCE_DIR}/data/inside/manifest.json --json --quiet)
set_tests_properties(planning_cli_part_inside_another PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "\"status\":\"invalid geometry\".*\"geometry\":\\[{\"severity\":\"error\",\"kind\":\"inside\",\"part\":\"BOX\",\"file\":\"box.obj\"")
add_test(NAME planning_cli_missing_mesh
         COMMAND plan_assembly ${CMAKE_CURRENT_SOURCE_DIR}/data/missing_mesh/manifest.json)
set_tests_properties(planning_cli_missing_mesh PROPERTIES LABELS unit TIMEOUT 30
  PASS_REGULAR_EXPRESSION "plan_assembly: [^\n]*missing_mesh/manifest.json: part 'CLIP': [^\n]*meshes/clip.stl: no such mesh file")
