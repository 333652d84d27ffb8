# The host's motion-job channel (EKI-style XML over TCP) and its message codec, which kuka_sim
# shares. No PCL: sim/kuka_sim pulls this folder in even for the safety-only build.
add_library(hc_motion_channel
  motion_xml.cpp
  motion_client.cpp)
add_library(hybridcell::motion_channel ALIAS hc_motion_channel)
target_include_directories(hc_motion_channel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_motion_channel PUBLIC hc_robot_io)
hc_target_options(hc_motion_channel)
