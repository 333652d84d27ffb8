# The installed system (issue 26): planner_host's configuration check, and the Debian packages
# installed into a clean Debian 12 root (install_in_clean_root.sh, label package).
if(TARGET planner_host)
  add_test(NAME planner_host_check_config_accepts_the_shipped_cell_and_names_a_bad_field
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_host_config.sh $<TARGET_FILE:planner_host>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(planner_host_check_config_accepts_the_shipped_cell_and_names_a_bad_field
    PROPERTIES LABELS "unit" TIMEOUT 60)
endif()
