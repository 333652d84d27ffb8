# hc_display_model: what the display shows, as plain types (display_state.hpp) with their JSON
# form, and SafetyStatus in words (safety_view.hpp). No server, no Boost, no page bundle: the
# cell's decisions (hc_cell) link this, never hc_display.
find_package(nlohmann_json REQUIRED)

add_library(hc_display_model STATIC src/display_state.cpp src/safety_view.cpp)
add_library(hybridcell::display_model ALIAS hc_display_model)
target_include_directories(hc_display_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_display_model PUBLIC hc_protocol PRIVATE nlohmann_json::nlohmann_json)
hc_target_options(hc_display_model)
