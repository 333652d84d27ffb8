find_package(PkgConfig REQUIRED)
pkg_check_modules(CPPUTEST REQUIRED IMPORTED_TARGET cpputest)

# Two test mains: the default keeps CppUTest's per-test leak detection on; suites that link
# libraries with their own lazily allocated statics (PCL, OMPL, assimp) use the quiet one.
add_library(hc_test_main STATIC common/test_main.cpp)
target_link_libraries(hc_test_main PUBLIC PkgConfig::CPPUTEST)
add_library(hc_test_main_noleak STATIC common/test_main.cpp)
target_compile_definitions(hc_test_main_noleak PRIVATE HC_TEST_NO_LEAK_CHECK=1)
target_link_libraries(hc_test_main_noleak PUBLIC PkgConfig::CPPUTEST)

# Shared test helpers (tests/common): the host stand-in that talks to safety_mcu over UDP
# (fake_host.hpp) and the allocation counter (alloc_counter.hpp; interposes malloc in the suites
# that link it).
find_package(Threads REQUIRED)
add_library(hc_test_fake_host STATIC common/fake_host.cpp)
target_include_directories(hc_test_fake_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(hc_test_fake_host PUBLIC hc_protocol Threads::Threads)
hc_target_options(hc_test_fake_host)
add_library(hc_test_alloc STATIC common/alloc_counter.cpp)
target_include_directories(hc_test_alloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
hc_target_options(hc_test_alloc)

foreach(dir protocol impairment safety_mcu hw_adapters sim vm model planning tracking parts motion world cell recording distributed display integration reliability soak fuzz static package packaging sanitize scripts)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    if(HC_SAFETY_ONLY AND dir MATCHES "^(model|planning|tracking|parts|motion|world|cell|recording|distributed|display|integration|reliability|soak)$")
      continue()
    endif()
    add_subdirectory(${dir})
  endif()
endforeach()

# The suites that count allocations, linked here because their folders' lists predate
# hc_test_alloc (the suites' own LIBS are the place for it).
foreach(suite safety_cycle_test test_modbus_link test_can_vcan)
  if(TARGET ${suite})
    target_link_libraries(${suite} PRIVATE hc_test_alloc)
  endif()
endforeach()
