# safety_mcu's process: configuration, sockets, loop timing and wiring around hc_safety_core.
add_library(hc_safety_app STATIC
  app_config.cpp
  config_check.cpp
  safety_cycle.cpp
  loop_stats.cpp
  realtime.cpp
  log_ring.cpp
  link_factory.cpp
  control_socket.cpp
  hardwired_stop.cpp
  sd_notify.cpp)
target_include_directories(hc_safety_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_safety_app PUBLIC hc_safety_core hc_protocol hc_fieldbus)
hc_target_options(hc_safety_app)

add_executable(safety_mcu main.cpp)
target_link_libraries(safety_mcu PRIVATE hc_safety_app)
hc_target_options(safety_mcu)

# The operator panel's reset and start buttons, as a command line (control_socket.hpp).
add_executable(safety_ctl safety_ctl.cpp)
target_link_libraries(safety_ctl PRIVATE hc_safety_app)
hc_target_options(safety_ctl)
