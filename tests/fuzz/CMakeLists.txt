# libFuzzer targets for every parser that takes outside input (fuzz/*.cpp, docs/reliability.md
# "Fuzzing"). Each ctest builds its target with clang (ASan + UBSan; rebuilt only when a source
# changed), replays fuzz/regressions/<name>/ and the seeds, then fuzzes for HC_FUZZ_SECONDS.
# The targets link only the pure parsing code and the header-only or shared libraries it needs,
# so none of them pulls in PCL or OMPL.
set(HC_FUZZ_SECONDS 15 CACHE STRING "Seconds each fuzz target runs in the test suite")
set(hc_fuzz_runner ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh)
set(hc_src ${CMAKE_SOURCE_DIR})

# hc_add_fuzz(NAME name SOURCES ... [ARGS clang-args...] [FLAGS libfuzzer-flags...])
function(hc_add_fuzz)
  cmake_parse_arguments(F "" "NAME" "SOURCES;ARGS;FLAGS" ${ARGN})
  add_test(NAME ${F_NAME}_fuzz
    COMMAND ${hc_fuzz_runner} ${F_NAME} ${HC_FUZZ_SECONDS} ${CMAKE_BINARY_DIR}/fuzz
            ${hc_src}/fuzz/corpus/${F_NAME} ${hc_src}/fuzz/regressions/${F_NAME} --
            ${hc_src}/fuzz/${F_NAME}_fuzz.cpp ${F_SOURCES} ${F_ARGS} COMMAND_EXPAND_LISTS)
  list(JOIN F_FLAGS " " flags)
  set_tests_properties(${F_NAME}_fuzz PROPERTIES LABELS "fuzz" TIMEOUT 600 SKIP_RETURN_CODE 77
                       ENVIRONMENT "FUZZ_FLAGS=${flags}")
endfunction()

set(eigen -isystem /usr/include/eigen3)
# The include folders the targets' interfaces name (add_test expands the lists), so the fuzz
# builds follow a moved header folder: the safety core's with the protocol's and Eigen's, the
# fieldbus links' and the motion channel's with robot_io's.
set(incs INTERFACE_INCLUDE_DIRECTORIES)
set(safety_inc "-I$<JOIN:$<TARGET_PROPERTY:hc_safety_core,${incs}>,$<SEMICOLON>-I>")
set(hw_inc "-I$<JOIN:$<TARGET_PROPERTY:hc_fieldbus,${incs}>,$<SEMICOLON>-I>"
           "-I$<JOIN:$<TARGET_PROPERTY:hc_motion_channel,${incs}>,$<SEMICOLON>-I>"
           -I${hc_src}/hw_adapters/host/include)
file(GLOB hc_fuzz_protocol_sources ${hc_src}/protocol/src/*.cpp)

hc_add_fuzz(NAME protocol SOURCES ${hc_fuzz_protocol_sources}
            ARGS -I${hc_src}/protocol/include -lsodium)
hc_add_fuzz(NAME robot_model
            SOURCES ${hc_src}/safety_mcu/core/src/kv_text.cpp
                    ${hc_src}/safety_mcu/core/src/robot_model.cpp
                    ${hc_src}/safety_mcu/core/src/stopping_data.cpp
                    ${hc_src}/safety_mcu/core/src/kinematics.cpp
            ARGS ${safety_inc} ${eigen})
hc_add_fuzz(NAME safety_config
            SOURCES ${hc_src}/safety_mcu/app/app_config.cpp
                    ${hc_src}/safety_mcu/core/src/kv_text.cpp
                    ${hc_src}/safety_mcu/core/src/robot_model.cpp
                    ${hc_src}/safety_mcu/core/src/stopping_data.cpp
                    ${hc_src}/safety_mcu/core/src/kinematics.cpp
            ARGS ${safety_inc} -I${hc_src}/safety_mcu/app ${eigen}
                 -DHC_FUZZ_CONFIG_DIR="${hc_src}/config"
            FLAGS -dict=${hc_src}/fuzz/dict/safety_config.dict)
hc_add_fuzz(NAME fieldbus SOURCES ${hc_src}/hw_adapters/fieldbus/fieldbus_map.cpp
            ARGS ${hw_inc} ${safety_inc} ${eigen})
hc_add_fuzz(NAME motion_xml SOURCES ${hc_src}/hw_adapters/motion/motion_xml.cpp
            ARGS ${hw_inc} ${safety_inc} ${eigen})

if(NOT HC_SAFETY_ONLY)
  hc_add_fuzz(NAME skeleton_json
              SOURCES ${hc_src}/hw_adapters/host/src/skeleton_json.cpp
                      ${hc_src}/hw_adapters/host/src/skeleton.cpp
              ARGS ${hw_inc} ${safety_inc} ${eigen})
  hc_add_fuzz(NAME skeleton_recording
              SOURCES ${hc_src}/hw_adapters/host/src/skeleton_recording.cpp
                      ${hc_src}/hw_adapters/host/src/skeleton_json.cpp
                      ${hc_src}/hw_adapters/host/src/skeleton.cpp
              ARGS ${hw_inc} ${safety_inc} ${eigen}
              FLAGS -max_len=16384)
  hc_add_fuzz(NAME tracking_config
              SOURCES ${hc_src}/planner_host/tracking/src/tracking_config.cpp
                      ${hc_src}/planner_host/tracking/src/calibration.cpp
                      ${hc_src}/hw_adapters/host/src/skeleton.cpp
              ARGS -I${hc_src}/planner_host/tracking/include ${hw_inc} ${safety_inc} ${eigen})
  hc_add_fuzz(NAME manifest
              SOURCES ${hc_src}/planner_host/model/src/manifest.cpp
                      ${hc_src}/planner_host/model/src/mesh_io.cpp
                      ${hc_src}/planner_host/model/src/mesh.cpp
              ARGS -I${hc_src}/planner_host/model/include ${eigen} -lassimp
              FLAGS -max_len=4096)
  hc_add_fuzz(NAME mesh
              SOURCES ${hc_src}/planner_host/model/src/mesh_io.cpp
                      ${hc_src}/planner_host/model/src/mesh.cpp
                      ${hc_src}/planner_host/parts/src/mesh.cpp
              ARGS -I${hc_src}/planner_host/model/include -I${hc_src}/planner_host/parts/include
                   ${eigen} -lassimp
              FLAGS -max_len=8192)
  hc_add_fuzz(NAME cell_config
              SOURCES ${hc_src}/planner_host/cell/src/cell_config.cpp
                      ${hc_src}/planner_host/motion/src/cell_layout.cpp
                      ${hc_src}/safety_mcu/core/src/robot_model.cpp
                      ${hc_src}/safety_mcu/core/src/stopping_data.cpp
                      ${hc_src}/safety_mcu/core/src/kv_text.cpp
                      ${hc_src}/safety_mcu/core/src/kinematics.cpp
              ARGS -I${hc_src}/planner_host/cell/include -I${hc_src}/planner_host/motion/include
                   ${hw_inc} ${safety_inc} ${eigen} -DHC_FUZZ_SOURCE_DIR="${hc_src}"
              FLAGS -max_len=8192)
  hc_add_fuzz(NAME event_log
              SOURCES ${hc_src}/planner_host/cell/src/event_log.cpp
                      ${hc_src}/planner_host/cell/src/cell_plan.cpp
                      ${hc_src}/planner_host/cell/src/cell_flow.cpp
                      ${hc_src}/planner_host/cell/src/flow_human.cpp
                      ${hc_src}/planner_host/cell/src/flow_robot.cpp
                      ${hc_src}/planner_host/cell/src/flow_view.cpp
                      ${hc_src}/planner_host/planning/src/precedence.cpp
                      ${hc_src}/planner_host/display/model/src/display_state.cpp
                      ${hc_src}/planner_host/display/model/src/safety_view.cpp
              ARGS -I${hc_src}/planner_host/cell/include -I${hc_src}/planner_host/planning/include
                   -I${hc_src}/planner_host/model/include
                   -I${hc_src}/planner_host/display/model/include ${safety_inc} ${eigen}
              FLAGS -max_len=32768)
  set(display_args -I${hc_src}/planner_host/display/src -I${hc_src}/planner_host/display/include
                   -I${hc_src}/planner_host/display/model/include ${safety_inc} ${eigen})
  hc_add_fuzz(NAME display_ws SOURCES ${hc_src}/planner_host/display/src/client_message.cpp
              ARGS ${display_args})
  hc_add_fuzz(NAME display_http SOURCES ${hc_src}/planner_host/display/src/file_table.cpp
              ARGS ${display_args})
endif()
