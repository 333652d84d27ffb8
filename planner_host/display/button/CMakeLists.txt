# hc_confirm_button: the physical "Done" button, a digital input of a Modbus TCP I/O module read
# by planner_host (libmodbus client, one polling thread). No display server, no cell logic.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
find_package(Threads REQUIRED)

add_library(hc_confirm_button STATIC src/confirm_button.cpp)
target_include_directories(hc_confirm_button PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_confirm_button PRIVATE PkgConfig::MODBUS PUBLIC Threads::Threads)
hc_target_options(hc_confirm_button)
