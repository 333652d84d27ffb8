cmake_minimum_required(VERSION 3.25)
project(hybridcell VERSION 0.1.0 LANGUAGES C CXX)

# The industrial PC gets a minimal install: protocol, safety_mcu and hw_adapters' fieldbus
# part only, with no PCL, OMPL or GUI library anywhere in the dependency graph.
option(HC_SAFETY_ONLY "Build only protocol, safety_mcu and the fieldbus adapters" OFF)
option(HC_BUILD_TESTS "Build the CppUTest suites" ON)
option(HC_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HC_SANITIZE_THREAD "Build with ThreadSanitizer" OFF)
option(HC_SANITIZER_TESTS "Register the ASan+UBSan build variant as a ctest test (label sanitize)" ON)
option(HC_TSAN_TEST "Also register the ThreadSanitizer variant of the safety components (label sanitize); with HC_SANITIZE_HOST_TEST also of the full tree" ON)
option(HC_SANITIZE_HOST_TEST "Also register the ASan+UBSan variant of the full tree, planner_host's unit suites (label sanitize;slow)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(HC_CCACHE ccache)
if(HC_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HC_CCACHE})
  set(CMAKE_C_COMPILER_LAUNCHER ${HC_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/cmake)
include(HybridcellOptions)
include(HybridcellTesting)

if(HC_BUILD_TESTS)
  enable_testing()
endif()

# Components, bottom of the dependency graph first, so every target a folder links already
# exists. safety_mcu's folders are listed one by one because hw_adapters sits between them: the
# fieldbus links speak safety_mcu/core's robot I/O types, and safety_mcu/app drives the links.
foreach(dir protocol safety_mcu/core hw_adapters safety_mcu/app safety_mcu/bench idl sim)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(NOT HC_SAFETY_ONLY AND EXISTS ${CMAKE_SOURCE_DIR}/planner_host/CMakeLists.txt)
  add_subdirectory(planner_host)
endif()
# Debian packages (cmake/Packaging.cmake); before HybridcellPackage, whose files go to -dev.
include(Packaging)
# find_package(hybridcell): the installed libraries and headers (cmake/HybridcellPackage.cmake).
include(HybridcellPackage)
if(HC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
