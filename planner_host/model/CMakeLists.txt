# The assembly model (issue 20): the manifest parser, the one mesh type and the one assimp loader.
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(assimp REQUIRED)

add_library(hc_model STATIC src/mesh.cpp src/mesh_io.cpp src/manifest.cpp src/geometry_check.cpp)
add_library(hybridcell::model ALIAS hc_model)
target_include_directories(hc_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_model PUBLIC Eigen3::Eigen PRIVATE nlohmann_json::nlohmann_json assimp::assimp)
hc_target_options(hc_model)
