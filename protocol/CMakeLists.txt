find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# The message types alone (messages.hpp: fixed-capacity structs and constants, no function to
# link), for components that fill or read messages but never frame them: header-only, no UDP,
# no libsodium. Its contract is messages.hpp; the folder's other headers need hc_protocol.
add_library(hc_protocol_messages INTERFACE)
add_library(hybridcell::protocol_messages ALIAS hc_protocol_messages)
target_include_directories(hc_protocol_messages INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_compile_features(hc_protocol_messages INTERFACE cxx_std_17)  # inline constexpr

# Framing (codec, CRC-32C, HMAC tag), the receiver's checker, key files and the UDP endpoints.
add_library(hc_protocol
  src/crc32c.cpp
  src/codec.cpp
  src/frame.cpp
  src/checker.cpp
  src/udp.cpp
  src/strings.cpp
  src/key_file.cpp)
add_library(hybridcell::protocol ALIAS hc_protocol)
target_include_directories(hc_protocol PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(hc_protocol PUBLIC hc_protocol_messages PRIVATE PkgConfig::SODIUM)
hc_target_options(hc_protocol)

add_subdirectory(tools)
