# A user's project: it knows hybridcell only through its installed package.
cmake_minimum_required(VERSION 3.25)
project(hybridcell_consumer LANGUAGES CXX)

find_package(hybridcell 0.1 REQUIRED)

add_executable(hybridcell_consumer main.cpp)
target_link_libraries(hybridcell_consumer PRIVATE
  hybridcell::protocol hybridcell::safety_core hybridcell::fieldbus)
