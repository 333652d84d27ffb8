find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(hc_display_test_net STATIC net_client.cpp cdp_client.cpp)
target_link_libraries(hc_display_test_net PUBLIC nlohmann_json::nlohmann_json PRIVATE Boost::headers)
hc_target_options(hc_display_test_net)
target_compile_options(hc_display_test_net PRIVATE -Wno-null-dereference)  # Asio, as in hc_display

set(display_test_defs HC_DISPLAY_WEB_ROOT="${HC_DISPLAY_WEB_ROOT}" HC_SOURCE_DIR="${hybridcell_SOURCE_DIR}")

# NO_LEAK_CHECK: the server's I/O thread allocates while the test thread does, and CppUTest's
# leak-detecting new/delete is not safe against concurrent allocation (it crashes, not just leaks).
hc_add_suite(NAME test_display_server
  SOURCES test_display_server.cpp test_display_websocket.cpp test_safety_view.cpp
  LIBS hc_display hc_display_test_net nlohmann_json::nlohmann_json
  LABELS unit TIMEOUT 120 NO_LEAK_CHECK)
target_compile_definitions(test_display_server PRIVATE ${display_test_defs})

# The browser bench (browser_page.hpp): demo states served to the real page in headless Chromium
# (Debian's chromium package); screenshots go to build/display_screenshots.
add_library(hc_display_test_browser STATIC browser_page.cpp)
target_include_directories(hc_display_test_browser PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hc_display_test_browser PUBLIC hc_display_demo hc_display_test_net
                                              nlohmann_json::nlohmann_json)
target_compile_definitions(hc_display_test_browser PRIVATE ${display_test_defs}
  HC_DISPLAY_SCREENSHOT_DIR="${CMAKE_BINARY_DIR}/display_screenshots")
hc_target_options(hc_display_test_browser)

# What the page shows for each state.
hc_add_suite(NAME test_display_browser
  SOURCES test_display_browser.cpp
  LIBS hc_display_test_browser LABELS integration TIMEOUT 300 NO_LEAK_CHECK)

# What the operator does on the page: confirm a step, turn the sound on, see the end of a run.
hc_add_suite(NAME test_display_operator
  SOURCES test_display_operator.cpp
  LIBS hc_display_test_browser LABELS integration TIMEOUT 300 NO_LEAK_CHECK)

# The physical "Done" button against a libmodbus I/O module started by the test.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
hc_add_suite(NAME test_confirm_button
  SOURCES test_confirm_button.cpp modbus_io_module.cpp
  LIBS hc_confirm_button PkgConfig::MODBUS LABELS integration TIMEOUT 120 NO_LEAK_CHECK)
