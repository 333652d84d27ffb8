# Bottom of the graph first: model (the assembly) under planning and parts; display before app,
# which compiles in the web root display sets (HC_DISPLAY_WEB_ROOT, empty on a first configure
# otherwise); app (the planner_host executable, all the wiring) last.
foreach(dir model planning tracking parts motion display cell recording dds app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
