# Robot motion for the cell: IK, OMPL joint-space planning against an FCL scene, timing, and the
# motion jobs / RobotPlan windows it turns into (docs/motion.md).
find_package(Eigen3 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)

# OMPL's headers are not clean under the strict warnings: one TU, relaxed options.
add_library(hc_motion_ompl OBJECT src/ompl_query.cpp)
target_include_directories(hc_motion_ompl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hc_motion_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(hc_motion_ompl PRIVATE Eigen3::Eigen hc_motion_channel hc_safety_core hc_planning_model)
hc_target_options_relaxed(hc_motion_ompl)

add_library(hc_motion STATIC src/cell_layout.cpp src/cell_scene.cpp src/ik.cpp src/motion_planner.cpp
                             src/transfer.cpp src/timed_path.cpp src/robot_plan_window.cpp
                             src/plan_tracker.cpp src/person_clearance.cpp
                             $<TARGET_OBJECTS:hc_motion_ompl>)
add_library(hybridcell::motion ALIAS hc_motion)
target_include_directories(hc_motion PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_motion PUBLIC hc_safety_core hc_motion_channel hc_protocol hc_planning_model
                                PRIVATE hc_planning fcl ${OMPL_LIBRARIES} nlohmann_json::nlohmann_json)
hc_target_options(hc_motion)

add_executable(bench_motion bench/bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE hc_motion hc_planning nlohmann_json::nlohmann_json)
target_compile_definitions(bench_motion PRIVATE
  HC_DEFAULT_CELL="${PROJECT_SOURCE_DIR}/config/cell/jet_engine_sim.json")
hc_target_options(bench_motion)
