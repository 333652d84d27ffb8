find_package(Eigen3 REQUIRED)
find_package(nlohmann_json REQUIRED)

# Planning's view of the assembly model (planner_host/model): its names for the model's types,
# the throwing manifest adapters, mesh primitives and the STL writer.
add_library(hc_planning_model STATIC src/mesh.cpp src/manifest.cpp)
target_include_directories(hc_planning_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_planning_model PUBLIC hc_model Eigen3::Eigen)
hc_target_options(hc_planning_model)

find_package(fcl REQUIRED)
find_package(ompl REQUIRED)

# FCL lives in collision.cpp, OMPL in removal_ompl.cpp only (each heavy TU is slow to build).
add_library(hc_planning_ompl OBJECT src/removal_ompl.cpp)
target_include_directories(hc_planning_ompl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hc_planning_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(hc_planning_ompl PRIVATE hc_model Eigen3::Eigen)
hc_target_options_relaxed(hc_planning_ompl)

add_library(hc_planning STATIC src/collision.cpp src/removal.cpp src/planner.cpp src/planner_refine.cpp src/planner_replay.cpp src/kmeans.cpp src/precedence.cpp
                               src/similarity.cpp src/instructions.cpp src/synthetic.cpp src/geometry.cpp src/interchangeable.cpp src/support.cpp src/support_order.cpp src/gearbox.cpp
                               src/twist_locks.cpp
                               $<TARGET_OBJECTS:hc_planning_ompl>)
target_include_directories(hc_planning PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_planning PUBLIC hc_planning_model PRIVATE fcl ${OMPL_LIBRARIES})
hc_target_options(hc_planning)

add_executable(plan_assembly apps/plan_assembly.cpp)
target_link_libraries(plan_assembly PRIVATE hc_planning nlohmann_json::nlohmann_json)
hc_target_options(plan_assembly)

# The bare OMPL + FCL baseline of the puzzle benchmark (bench only; OMPL headers need relaxed flags).
add_library(hc_bench_bare_ompl OBJECT bench/bare_ompl.cpp)
target_include_directories(hc_bench_bare_ompl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hc_bench_bare_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(hc_bench_bare_ompl PRIVATE hc_model Eigen3::Eigen fcl)
hc_target_options_relaxed(hc_bench_bare_ompl)

add_executable(bench_planning bench/bench_planning.cpp bench/puzzle_bench.cpp
                              $<TARGET_OBJECTS:hc_bench_bare_ompl>)
target_link_libraries(bench_planning PRIVATE hc_planning nlohmann_json::nlohmann_json fcl ${OMPL_LIBRARIES})
hc_target_options(bench_planning)
