# Debian packages from this tree (`cpack -G DEB` in the build folder; packaging/README.md):
#
#   hybridcell-safety    the industrial PC: safety_mcu, safety_ctl (protocol and the fieldbus
#                        adapters are linked in), /etc/hybridcell/safety_mcu.conf and the robot
#                        files, safety_mcu.service, the system user and a generated channel key
#   hybridcell-kuka-sim  the simulated robot controller (optional, hardware-free cells)
#   hybridcell-host      the perception workstation: planner_host, its tools, the display's page,
#                        the jet-engine data, the cell and tracking files, planner_host.service
#   hybridcell-dev       headers, static libraries and the CMake package (HybridcellPackage.cmake)
#
# Files a user edits are conffiles under /etc/hybridcell/, read-only data lives under
# /usr/share/hybridcell/, units under /lib/systemd/system (Debian 12's place). The shipped
# configuration files are installed with the few edits an installed system needs (paths, start
# after restart), made here so that one file stays the source. Dependencies come from
# dpkg-shlibdeps. Included from the top-level CMakeLists.txt after all components and before
# HybridcellPackage, whose install rules thereby belong to hybridcell-dev.
include(GNUInstallDirs)

set(CMAKE_INSTALL_DEFAULT_COMPONENT_NAME dev)
set(hc_etc /etc/hybridcell)
set(hc_share ${CMAKE_INSTALL_DATADIR}/hybridcell)
set(hc_units /lib/systemd/system)
set(hc_pkg_dir ${PROJECT_BINARY_DIR}/packaging)
# The integrator who builds the packages for a site names themselves (lintian wants a real host).
set(HC_PACKAGE_MAINTAINER "hybridcell maintainers <hybridcell@example.org>" CACHE STRING
    "Maintainer field of the Debian packages")

# hc_install_config(SOURCE SUBDIR COMPONENT [FROM TO]...): installs SOURCE as a conffile in
# /etc/hybridcell/SUBDIR with each FROM replaced by TO; a FROM that is missing stops the
# configure, so a renamed key in the shipped file cannot slip past the package.
function(hc_install_config source subdir component)
  file(READ ${source} text)
  set(edits ${ARGN})
  while(edits)
    list(POP_FRONT edits from to)
    string(FIND "${text}" "${from}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "Packaging: '${from}' not found in ${source}")
    endif()
    string(REPLACE "${from}" "${to}" text "${text}")
  endwhile()
  get_filename_component(name ${source} NAME)
  set(out ${hc_pkg_dir}/etc/${subdir}/${name})
  file(CONFIGURE OUTPUT ${out} CONTENT "${text}" @ONLY)
  set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${source})
  install(FILES ${out} DESTINATION ${hc_etc}/${subdir} COMPONENT ${component})
  string(REGEX REPLACE "/$" "" dir "${hc_etc}/${subdir}")
  set_property(GLOBAL APPEND PROPERTY hc_conffiles_${component} ${dir}/${name})
endfunction()

# hc_package_control(COMPONENT PACKAGE MAKE_KEY UNIT): conffiles and maintainer scripts.
function(hc_package_control component package make_key unit)
  set(HC_PACKAGE ${package})
  set(HC_MAKE_KEY ${make_key})
  set(HC_UNIT ${unit})
  set(dir ${hc_pkg_dir}/control/${component})
  get_property(conffiles GLOBAL PROPERTY hc_conffiles_${component})
  list(JOIN conffiles "\n" lines)
  file(CONFIGURE OUTPUT ${dir}/conffiles CONTENT "${lines}\n")
  set(extra ${dir}/conffiles)
  foreach(script postinst postrm prerm)
    configure_file(${PROJECT_SOURCE_DIR}/packaging/debian/${script}.in ${dir}/${script} @ONLY)
    list(APPEND extra ${dir}/${script})
  endforeach()
  string(TOUPPER ${component} c)
  set(CPACK_DEBIAN_${c}_PACKAGE_CONTROL_EXTRA "${extra}" PARENT_SCOPE)
endfunction()

# /usr/share/doc/PACKAGE: copyright, the changelog of a native package (changelog.gz, gzip -9n,
# as lintian wants) and the deployment guide.
function(hc_package_docs component package)
  set(dir ${hc_pkg_dir}/doc/${package})
  string(TIMESTAMP date "%a, %d %b %Y %H:%M:%S +0000" UTC)  # honours SOURCE_DATE_EPOCH
  file(CONFIGURE OUTPUT ${dir}/changelog CONTENT
    "${package} (${PROJECT_VERSION}) unstable; urgency=medium\n\n  * Built from the hybridcell tree (git log has the history).\n\n -- ${HC_PACKAGE_MAINTAINER}  ${date}\n")
  execute_process(COMMAND gzip -9nf ${dir}/changelog COMMAND_ERROR_IS_FATAL ANY)
  set(overrides ${PROJECT_SOURCE_DIR}/packaging/debian/${package}.lintian-overrides)
  if(EXISTS ${overrides})  # the documented exceptions (packaging/README.md)
    install(FILES ${overrides} DESTINATION ${CMAKE_INSTALL_DATADIR}/lintian/overrides
            RENAME ${package} COMPONENT ${component})
  endif()
  install(FILES ${dir}/changelog.gz ${PROJECT_SOURCE_DIR}/packaging/debian/copyright
                ${PROJECT_SOURCE_DIR}/docs/deployment.md
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${package} COMPONENT ${component})
endfunction()

# --- hybridcell-safety
install(TARGETS safety_mcu safety_ctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT safety)
hc_install_config(${PROJECT_SOURCE_DIR}/config/safety_mcu.conf "" safety
  "control_socket = safety_mcu.ctl" "control_socket = /run/hybridcell/safety_mcu.ctl"
  "start_required_at_startup = false" "start_required_at_startup = true")
foreach(f kr6r900sixx.robot kr6r900sixx.stopping lbr_iiwa7_r800.robot)
  hc_install_config(${PROJECT_SOURCE_DIR}/config/robots/${f} robots/ safety)
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/packaging/systemd/safety_mcu.service DESTINATION ${hc_units}
        COMPONENT safety)
hc_package_control(safety hybridcell-safety yes safety_mcu.service)
hc_package_docs(safety hybridcell-safety)
set(hc_components safety)

# --- hybridcell-kuka-sim
if(TARGET kuka_sim)
  install(TARGETS kuka_sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT kuka_sim)
  # kuka_sim's compiled-in defaults name the source tree: installed, it is started with
  # --robot /etc/hybridcell/robots/kr6r900sixx.robot --braking this file.
  install(FILES ${PROJECT_SOURCE_DIR}/sim/kuka_sim/data/kr6r900sixx_braking.txt
          DESTINATION ${hc_share}/kuka_sim COMPONENT kuka_sim)
  # The controller's EthernetKRL channel file, where the tree has it (its motion server reads
  # it: --eki-config /usr/share/hybridcell/kuka_sim/HcJobs.xml).
  if(EXISTS ${PROJECT_SOURCE_DIR}/kuka/EthernetKRL/HcJobs.xml)
    install(FILES ${PROJECT_SOURCE_DIR}/kuka/EthernetKRL/HcJobs.xml
            DESTINATION ${hc_share}/kuka_sim COMPONENT kuka_sim)
  endif()
  hc_package_docs(kuka_sim hybridcell-kuka-sim)
  list(APPEND hc_components kuka_sim)
endif()

# --- hybridcell-host
if(TARGET planner_host)
  install(TARGETS planner_host plan_assembly identify_part track_humans
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT host)
  install(DIRECTORY ${HC_DISPLAY_WEB_ROOT}/ DESTINATION ${hc_share}/display COMPONENT host)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${hc_share}/data COMPONENT host)
  foreach(f jet_engine_hw.json jet_engine_sim.json)
    hc_install_config(${PROJECT_SOURCE_DIR}/config/cell/${f} cell/ host
      "\"../../data/" "\"/usr/share/hybridcell/data/" "\"../robots/" "\"robots/")
  endforeach()
  hc_install_config(${PROJECT_SOURCE_DIR}/config/cell/jet_engine_sim_sensors.json cell/ host)
  file(GLOB hc_tracking_files ${PROJECT_SOURCE_DIR}/config/tracking/*.json)
  foreach(f ${hc_tracking_files})
    hc_install_config(${f} tracking/ host)
  endforeach()
  # The host's own copy of the robot files, in cell/robots/ (the cell files are edited to name
  # it), so a workstation needs no safety package and a machine with both has no file owned
  # twice. Where both run on one machine, keep the two copies equal.
  foreach(f kr6r900sixx.robot kr6r900sixx.stopping)
    hc_install_config(${PROJECT_SOURCE_DIR}/config/robots/${f} cell/robots/ host)
  endforeach()
  install(FILES ${PROJECT_SOURCE_DIR}/packaging/systemd/planner_host.service DESTINATION ${hc_units}
          COMPONENT host)
  hc_package_control(host hybridcell-host no planner_host.service)
  hc_package_docs(host hybridcell-host)
  list(APPEND hc_components host)
endif()

hc_package_docs(dev hybridcell-dev)
list(APPEND hc_components dev)

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME hybridcell)
set(CPACK_PACKAGE_VENDOR hybridcell)
set(CPACK_PACKAGE_CONTACT "${HC_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_COMPONENTS_ALL ${hc_components})
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_PACKAGE_SECTION misc)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_SAFETY_PACKAGE_NAME hybridcell-safety)
set(CPACK_DEBIAN_SAFETY_PACKAGE_DEPENDS adduser)
set(CPACK_COMPONENT_SAFETY_DESCRIPTION "hybridcell stop-go safety loop for the industrial PC
safety_mcu monitors the separation between the humans and the robot of a
hybrid assembly cell every cycle and commands RUN, SLOW or STOP over
Modbus TCP or CAN; safety_ctl resets and starts it. Installs the systemd
unit safety_mcu.service and its configuration in /etc/hybridcell.")
set(CPACK_DEBIAN_KUKA_SIM_PACKAGE_NAME hybridcell-kuka-sim)
set(CPACK_COMPONENT_KUKA_SIM_DESCRIPTION "hybridcell simulated KUKA robot controller
kuka_sim speaks the fieldbus map and motion channel of the hybridcell
robot program and brakes as the real robot brakes, for cells without
hardware.")
set(CPACK_DEBIAN_HOST_PACKAGE_NAME hybridcell-host)
set(CPACK_DEBIAN_HOST_PACKAGE_DEPENDS adduser)
set(CPACK_COMPONENT_HOST_DESCRIPTION "hybridcell perception workstation software
planner_host tracks the humans and parts of a hybrid assembly cell,
plans the assembly, drives the robot's transfers and serves the operator
display. Installs planner_host.service, the jet-engine assembly data and
the cell configuration in /etc/hybridcell.")
set(CPACK_DEBIAN_DEV_PACKAGE_NAME hybridcell-dev)
set(CPACK_DEBIAN_DEV_PACKAGE_SECTION libdevel)
set(CPACK_DEBIAN_DEV_PACKAGE_DEPENDS "libeigen3-dev, libmodbus-dev, libsodium-dev")
set(CPACK_COMPONENT_DEV_DESCRIPTION "hybridcell protocol, safety core and fieldbus libraries
Static libraries, headers and the CMake package
(find_package(hybridcell)) of the hybridcell wire protocol, the
platform-free safety core and the fieldbus robot links.")
include(CPack)
