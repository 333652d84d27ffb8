# The DDS message package of the perception side (issue 25, docs/distributed.md): ROS 2-shaped
# IDL (rmw naming: module dds_, type names suffixed "_") compiled to C with Cyclone DDS's idlc,
# and the small C++ layer both ends use (topic names, QoS, frame conversion).
# Host side only: the safety-only build has no perception side.
if(HC_SAFETY_ONLY)
  return()
endif()
find_package(CycloneDDS REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
# Debian's CycloneDDSConfig exports no idlc target; the compiler is /usr/bin/idlc (cyclonedds-dev).
find_program(HC_IDLC idlc REQUIRED)

set(HC_IDL_FILES builtin_interfaces/msg/Time.idl std_msgs/msg/Header.idl geometry_msgs/msg/Point.idl
                 hybridcell_msgs/msg/SkeletonFrame.idl hybridcell_msgs/msg/HumanSpheres.idl
                 hybridcell_msgs/msg/ClockExchange.idl sensor_msgs/msg/JointState.idl
                 hybridcell_msgs/msg/SafetyStatus.idl hybridcell_msgs/msg/Instruction.idl
                 hybridcell_msgs/msg/CellEvent.idl)
# The control points' depth scans (scan_topic.hpp).
list(APPEND HC_IDL_FILES sensor_msgs/msg/PointField.idl sensor_msgs/msg/PointCloud2.idl
                         hybridcell_msgs/msg/DepthScan.idl)
# Any change to an included IDL file regenerates all (the files include each other).
list(TRANSFORM HC_IDL_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ OUTPUT_VARIABLE HC_IDL_FILES_ABS)
set(HC_IDL_OUT ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(HC_IDL_SOURCES)
foreach(idl ${HC_IDL_FILES})
  string(REGEX REPLACE "\\.idl$" "" stem ${idl})
  add_custom_command(
    OUTPUT ${HC_IDL_OUT}/${stem}.c ${HC_IDL_OUT}/${stem}.h
    COMMAND ${CMAKE_COMMAND} -E make_directory ${HC_IDL_OUT}
    COMMAND ${HC_IDLC} -I ${CMAKE_CURRENT_SOURCE_DIR} -b ${CMAKE_CURRENT_SOURCE_DIR} -o ${HC_IDL_OUT}
            ${CMAKE_CURRENT_SOURCE_DIR}/${idl}
    DEPENDS ${HC_IDL_FILES_ABS}
    COMMENT "idlc ${idl}")
  list(APPEND HC_IDL_SOURCES ${HC_IDL_OUT}/${stem}.c)
endforeach()

# Generated C: not held to the project's C++ warning set.
add_library(hc_dds_msgs STATIC ${HC_IDL_SOURCES})
target_include_directories(hc_dds_msgs SYSTEM PUBLIC ${HC_IDL_OUT})
target_link_libraries(hc_dds_msgs PUBLIC CycloneDDS::ddsc)
set_target_properties(hc_dds_msgs PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(hc_dds_common STATIC src/skeleton_topic.cpp src/clock_topic.cpp src/participant.cpp
                                 src/spheres_topic.cpp src/cell_topics.cpp)
target_include_directories(hc_dds_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_dds_common PUBLIC hc_dds_msgs hc_hw_host hc_protocol Eigen3::Eigen)
target_sources(hc_dds_common PRIVATE src/scan_topic.cpp)
hc_target_options(hc_dds_common)
