# The installed package (cmake/HybridcellPackage.cmake) serves a project outside the tree:
# consume_installed_package.sh installs this build into a fresh prefix, configures
# consumer/ against it with find_package(hybridcell REQUIRED), builds it and runs it. About 15 s.
# Not in sanitized builds: their libraries need the sanitizer runtimes, which the package does
# not hand on (the sanitize options are PRIVATE to each target).
if(NOT HC_SANITIZE AND NOT HC_SANITIZE_THREAD)
  add_test(NAME installed_package_serves_a_consumer_project
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consume_installed_package.sh ${CMAKE_COMMAND}
            ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer
            ${CMAKE_CURRENT_BINARY_DIR}/installed_package
            ${PROJECT_SOURCE_DIR}/config/robots/kr6r900sixx.robot
            -G ${CMAKE_GENERATOR} -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER}
            -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
  set_tests_properties(installed_package_serves_a_consumer_project PROPERTIES
    LABELS "static" TIMEOUT 120)
endif()
