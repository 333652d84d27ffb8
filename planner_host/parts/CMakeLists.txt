# Part tracking (issue 7). hc_parts_core: registration, identification, control points and scan
# refinement on the project's own types (Eigen; meshes and manifest from planner_host/model; no
# PCL). hc_parts_pcl: the PCL edge (segmentation, ICP/GICP baselines, PCD/PLY io), kept to few
# translation units for build time.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search sample_consensus segmentation filters registration features)

add_library(hc_parts_core STATIC
  src/kdtree.cpp src/mesh.cpp src/weopa.cpp src/iterative_weopa.cpp
  src/symmetry.cpp src/identify.cpp src/flip_probe.cpp src/control_points.cpp src/tsdf.cpp src/fusion.cpp src/part_set.cpp)
target_include_directories(hc_parts_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_parts_core PUBLIC hc_model Eigen3::Eigen)
hc_target_options(hc_parts_core)

add_library(hc_parts_pcl STATIC src/segmentation.cpp src/baselines.cpp src/feature_baseline.cpp src/fpfh_features.cpp src/scan_io.cpp)
target_include_directories(hc_parts_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(hc_parts_pcl PUBLIC hc_parts_core PRIVATE ${PCL_LIBRARIES})
hc_target_options_relaxed(hc_parts_pcl)
# g++ 12 reports a false array-bounds hit inside Eigen::umeyama as instantiated by PCL registration.
target_compile_options(hc_parts_pcl PRIVATE -Wno-array-bounds)

add_executable(identify_part tools/identify_part.cpp)
target_link_libraries(identify_part PRIVATE hc_parts_pcl nlohmann_json::nlohmann_json)
hc_target_options(identify_part)

add_executable(bench_registration tools/bench_registration.cpp tools/bench_scenes.cpp tools/bench_general.cpp)
target_link_libraries(bench_registration PRIVATE hc_parts_pcl hc_scanner nlohmann_json::nlohmann_json)
hc_target_options(bench_registration)
