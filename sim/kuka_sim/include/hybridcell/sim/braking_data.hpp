// kuka_sim's own braking data (sim/kuka_sim/data/*_braking.txt): how long the simulated robot
// takes to brake an axis from a speed, per stop category. Deliberately separate from
// safety_mcu's stopping data (safety/stopping_data.hpp): the simulated robot is what safety_mcu's
// bound is tested against. File format: the data file's header and docs/safety.md.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::sim {

inline constexpr std::size_t kMaxBrakingPoints = 8;

struct BrakingData {
  std::size_t axis_count = 0;
  std::size_t speed_count = 0;
  std::array<double, kMaxBrakingPoints> speed_fraction{};  // increasing, in (0, 1]
  // [category - 1][axis][speed point]: braking time (s) from the first braking cycle to
  // standstill of the axis braking alone from that speed; categories 1 and 2.
  std::array<std::array<std::array<double, kMaxBrakingPoints>, safety::kMaxRobotJoints>, 2>
      time_s{};
};

// False with `*error` naming the line and key when a key is missing, unknown or repeated, or a
// row is not positive and non-decreasing. Configuration time; allocates.
[[nodiscard]] bool parse_braking_data(std::string_view text, BrakingData* out,
                                      std::string* error);
// Reads and parses a file; errors are prefixed with the path.
[[nodiscard]] bool load_braking_data(const std::string& path, BrakingData* out,
                                     std::string* error);

// Braking time (s) of `axis` from `speed_fraction` of its maximum speed for stop category 1 or
// 2: linear between zero speed and the table's points, proportional beyond the last one.
double axis_braking_time_s(const BrakingData& d, int category, std::size_t axis,
                           double speed_fraction);

// The file shipped with kuka_sim (the KR 6 R900 sixx's).
const char* default_braking_file();

}  // namespace hybridcell::sim
