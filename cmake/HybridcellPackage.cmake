# The installed CMake package: `cmake --install` puts the libraries a user links, their public
# headers and hybridcellConfig.cmake under the prefix, and a project of the user's own gets them
# with find_package(hybridcell REQUIRED) as hybridcell::<name> (tests/package builds one).
#
#   hybridcell::protocol_messages  messages.hpp only: header-only, no UDP, no libsodium
#   hybridcell::protocol           framing, checker, key files, UDP (libsodium)
#   hybridcell::robot_io           robot_io.hpp only: header-only
#   hybridcell::safety_core        the platform-free safety core (Eigen)
#   hybridcell::fieldbus           Modbus TCP and SocketCAN robot links (libmodbus, threads)
#   hybridcell::motion_channel     the motion-job channel (full tree only)
#
# planner_host's libraries are not in the package: they carry PCL, OMPL, FCL, assimp and Boost
# in their interfaces, which a config file would have to find again for every user.
# Included from the top-level CMakeLists.txt after all components, so the targets exist.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(hc_package_targets hc_protocol_messages hc_protocol hc_robot_io hc_safety_core hc_fieldbus)
# The safety-only build (the industrial PC) also compiles the motion channel for kuka_sim, but
# the IPC does not speak it: its package stays protocol, safety core and fieldbus.
if(NOT HC_SAFETY_ONLY)
  list(APPEND hc_package_targets hc_motion_channel)
endif()

# Exported as hybridcell::<name without hc_>, the same names as the aliases in the build. Each
# component keeps its public headers in <its folder>/include, which its INSTALL_INTERFACE names
# `include` under the prefix.
set(hc_package_headers)
foreach(hc_target ${hc_package_targets})
  string(REGEX REPLACE "^hc_" "" hc_export_name ${hc_target})
  set_target_properties(${hc_target} PROPERTIES EXPORT_NAME ${hc_export_name})
  get_target_property(hc_folder ${hc_target} SOURCE_DIR)
  list(APPEND hc_package_headers ${hc_folder}/include/)
endforeach()
list(REMOVE_DUPLICATES hc_package_headers)

install(TARGETS ${hc_package_targets} EXPORT hybridcellTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${hc_package_headers} DESTINATION include FILES_MATCHING PATTERN "*.hpp")

set(hc_package_dir ${CMAKE_INSTALL_LIBDIR}/cmake/hybridcell)
install(EXPORT hybridcellTargets NAMESPACE hybridcell:: DESTINATION ${hc_package_dir})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/hybridcellConfig.cmake.in
  ${PROJECT_BINARY_DIR}/hybridcellConfig.cmake INSTALL_DESTINATION ${hc_package_dir})
# 0.x: a minor version may change the interfaces.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/hybridcellConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/hybridcellConfig.cmake
              ${PROJECT_BINARY_DIR}/hybridcellConfigVersion.cmake
        DESTINATION ${hc_package_dir})
