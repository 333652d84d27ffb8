# hc_tracking_eval: the tracker scored against a simulated cell's ground truth (sim/humans).
# Benchmark and tests only; production targets never link it.
add_library(hc_tracking_eval src/evaluation.cpp src/calibration_eval.cpp)
target_include_directories(hc_tracking_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hc_tracking_eval PUBLIC hc_tracking hc_humans)
hc_target_options(hc_tracking_eval)
