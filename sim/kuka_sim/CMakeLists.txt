# kuka_sim: the simulated KR C4. Built in the safety-only configuration too (the integration
# tests need it), so it pulls in the motion-channel codec itself when hw_adapters skipped it.
if(NOT TARGET hc_motion_channel)
  add_subdirectory(${PROJECT_SOURCE_DIR}/hw_adapters/motion ${CMAKE_BINARY_DIR}/hw_adapters/motion)
endif()
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
# The EthernetKRL configuration (kuka/EthernetKRL/HcJobs.xml) is read with expat.
find_package(EXPAT REQUIRED)

add_library(hc_kuka_sim
  src/braking_data.cpp
  src/controller_model.cpp
  src/controller_report.cpp
  src/eki_config.cpp
  src/kuka_sim.cpp
  src/modbus_server.cpp
  src/can_port.cpp
  src/motion_server.cpp)
target_include_directories(hc_kuka_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(hc_kuka_sim PUBLIC hc_fieldbus hc_motion_channel hc_safety_core
                                  PRIVATE PkgConfig::MODBUS EXPAT::EXPAT)
hc_target_options(hc_kuka_sim)
# The simulated robot's own braking data (not safety_mcu's stopping data).
target_compile_definitions(hc_kuka_sim PRIVATE
  HC_KUKA_SIM_BRAKING_FILE="${CMAKE_CURRENT_SOURCE_DIR}/data/kr6r900sixx_braking.txt"
  # The controller's own channel file, shipped in kuka/: kuka_sim serves what the KR C4 loads.
  HC_KUKA_SIM_EKI_FILE="${PROJECT_SOURCE_DIR}/kuka/EthernetKRL/HcJobs.xml")

add_executable(kuka_sim src/main.cpp)
target_compile_definitions(kuka_sim PRIVATE
  HC_DEFAULT_ROBOT_FILE="${PROJECT_SOURCE_DIR}/config/robots/kr6r900sixx.robot")
target_link_libraries(kuka_sim PRIVATE hc_kuka_sim)
hc_target_options(kuka_sim)

# STOP-decision-to-controller latency per link (docs/performance.md).
add_executable(bench_fieldbus bench/bench_fieldbus.cpp)
target_compile_definitions(bench_fieldbus PRIVATE
  HC_DEFAULT_ROBOT_FILE="${PROJECT_SOURCE_DIR}/config/robots/kr6r900sixx.robot")
target_link_libraries(bench_fieldbus PRIVATE hc_kuka_sim hc_fieldbus)
hc_target_options(bench_fieldbus)
