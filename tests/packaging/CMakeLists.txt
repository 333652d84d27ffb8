# The installed system (issue 26): planner_host's configuration check, and the Debian packages
# installed into a clean Debian 12 root (install_in_clean_root.sh, label package).
if(TARGET planner_host)
  add_test(NAME planner_host_check_config_accepts_the_shipped_cell_and_names_a_bad_field
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_host_config.sh $<TARGET_FILE:planner_host>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(planner_host_check_config_accepts_the_shipped_cell_and_names_a_bad_field
    PROPERTIES LABELS "unit" TIMEOUT 60)
endif()

# About 3 min on a machine without the cached root (mmdebstrap ~45 s, the host's dependencies
# ~50 s), 1.5 min with it. Needs root; skipped (exit 77) elsewhere. cpack packs what the build
# made, so it runs after a full build (scripts/run-tests.sh).
if(NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD AND TARGET safety_host_peer)
  add_test(NAME debian_packages_install_and_run_in_a_clean_root
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_in_clean_root.sh ${CMAKE_BINARY_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/clean_root $<TARGET_FILE:safety_host_peer>)
  set_tests_properties(debian_packages_install_and_run_in_a_clean_root PROPERTIES
    LABELS "package" TIMEOUT 420 SKIP_RETURN_CODE 77)
endif()
