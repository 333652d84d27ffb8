# safety_mcu's process: configuration, sockets, loop timing and wiring around hc_safety_core.
add_library(hc_safety_app STATIC
  app_config.cpp
  safety_cycle.cpp
  loop_stats.cpp
  realtime.cpp
  log_ring.cpp
  link_factory.cpp
  control_socket.cpp
  hardwired_stop.cpp)
target_include_directories(hc_safety_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/hw_adapters/include)
target_link_libraries(hc_safety_app PUBLIC hc_safety_core hc_protocol)
hc_target_options(hc_safety_app)

add_executable(safety_mcu main.cpp)
target_link_libraries(safety_mcu PRIVATE hc_safety_app)
hc_target_options(safety_mcu)

# hw_adapters is configured after safety_mcu; decide about the fieldbus links once the whole
# tree is known, so the app uses them as soon as that target exists.
function(hc_safety_app_link_fieldbus)
  if(TARGET hc_fieldbus)
    target_link_libraries(hc_safety_app PUBLIC hc_fieldbus)
    target_compile_definitions(hc_safety_app PRIVATE HC_HAVE_FIELDBUS=1)
  else()
    message(STATUS "safety_mcu: hc_fieldbus not found; the app reports the fieldbus as unavailable")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY ${PROJECT_SOURCE_DIR} CALL hc_safety_app_link_fieldbus)

# The operator panel's reset and start buttons, as a command line (control_socket.hpp).
add_executable(safety_ctl safety_ctl.cpp)
target_link_libraries(safety_ctl PRIVATE hc_safety_app)
hc_target_options(safety_ctl)
