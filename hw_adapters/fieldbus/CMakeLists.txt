# The industrial PC's robot links. No PCL, no host libraries: this target goes on the IPC.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)

add_library(hc_fieldbus
  fieldbus_map.cpp
  link_status.cpp
  modbus_link.cpp
  can_link.cpp)
add_library(hybridcell::fieldbus ALIAS hc_fieldbus)
target_include_directories(hc_fieldbus PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
find_package(Threads REQUIRED)
# The maps and links speak robot_io.hpp's plain types; nothing of the safety core is linked.
target_link_libraries(hc_fieldbus PUBLIC hc_robot_io PkgConfig::MODBUS Threads::Threads)
hc_target_options(hc_fieldbus)
