// Shared bits of the protocol's demo tools and benchmark: sample messages, the clock, and a
// tiny argument reader. Not part of the library's API.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <string>

#include "hybridcell/protocol/clock.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::protocol::tools {

inline constexpr std::uint16_t kHostId = 1;    // planner_host
inline constexpr std::uint16_t kSafetyId = 2;  // safety_mcu

using protocol::monotonic_us;  // hybridcell/protocol/clock.hpp

// `humans` people with `spheres` spheres each, placed deterministically from `seed`.
HumanSpheres sample_spheres(int humans, int spheres, std::uint32_t seed);

// "--name value" lookup; returns `fallback` when absent. Exits with a message on a bad number.
std::string arg(int argc, char** argv, const std::string& name, const std::string& fallback);
long arg_long(int argc, char** argv, const std::string& name, long fallback);
bool has_flag(int argc, char** argv, const std::string& name);

// The first argument that is neither one of `valued` (each followed by its value) nor one of
// `flags`; "" when every argument is known. A valued option without its value is returned too.
std::string unknown_option(int argc, char** argv, std::initializer_list<const char*> valued,
                           std::initializer_list<const char*> flags);

}  // namespace hybridcell::protocol::tools
