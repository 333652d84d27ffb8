# display before cell: cell compiles in the web root display sets (HC_DISPLAY_WEB_ROOT), which
# is empty on a first configure otherwise.
foreach(dir model planning tracking parts motion display cell)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
