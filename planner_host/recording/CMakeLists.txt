# Recordings of a cell session (issue 25): an MCAP writer written from the specification and the
# cell's channels on top of it. No threads or sockets of its own; planner_host/app feeds it.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json REQUIRED)

add_library(hc_recording STATIC src/mcap_writer.cpp src/mcap_summary.cpp src/cell_recorder.cpp
                         src/cell_recorder_scan.cpp)
target_include_directories(hc_recording PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_recording PUBLIC hc_hw_host hc_protocol_messages PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)
hc_target_options(hc_recording)
