# The cell (issue 8): configuration, the decision core CellFlow, the event log and replay, and
# the planner_host executable that runs the whole host in one process.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)

add_library(hc_cell STATIC src/cell_config.cpp src/cell_plan.cpp src/cell_plan_build.cpp src/cell_flow.cpp
                           src/event_log.cpp)
target_include_directories(hc_cell PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_cell PUBLIC hc_display hc_planning Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json)
hc_target_options(hc_cell)
set_source_files_properties(src/cell_config.cpp src/cell_plan.cpp src/event_log.cpp
                            PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
