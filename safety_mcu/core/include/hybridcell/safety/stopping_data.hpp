// Stopping data the way an integrator gets it: the ISO 10218-1 Annex B table of stopping times
// and distances (axes 1-3, stop categories 0 and 1, at 33/66/100 % speed, payload and
// extension) from the robot's specification. File format and shipped values: docs/safety.md
// ("Path-synchronous braking and stopping data"); a robot description names the file with
// `stopping_data = FILE` (robot_model.hpp).
//
// The roll-out does not know the payload or the arm's extension, nor which of the categories
// the controller will execute, so the loader keeps the envelope: per axis and speed point the
// largest time (and distance) over categories, payloads and extensions.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::safety {

inline constexpr std::size_t kMaxStopSpeedPoints = 8;  // speed points per table row
inline constexpr std::size_t kMaxStopTableColumns = 4;  // payload or extension fractions

struct StoppingTable {
  std::size_t axis_count = 0;  // table axes A1..A<axis_count>; 0: no table loaded
  std::size_t speed_count = 0;
  std::array<double, kMaxStopSpeedPoints> speed_fraction{};  // increasing, in (0, 1]
  // Envelope over categories 0/1, payloads and extensions. Time from the stop signal at the
  // controller to standstill (s), the controller's reaction included; angle in rad.
  std::array<std::array<double, kMaxStopSpeedPoints>, kMaxRobotJoints> time_s{};
  std::array<std::array<double, kMaxStopSpeedPoints>, kMaxRobotJoints> angle_rad{};
};

// Parses the text of a stopping data file for a robot of `joint_count` joints. False with
// `*error` naming the line and key ("line 40: stop1.a2.p100.e66.time_s: ...") when a key is
// missing, unknown or repeated, a row has the wrong count, or a row is not positive and
// non-decreasing with the speed. Allocates; configuration time only.
[[nodiscard]] bool parse_stopping_table(std::string_view text, std::size_t joint_count,
                                        StoppingTable* out, std::string* error);

// Reads and parses a file; errors are prefixed with the path.
[[nodiscard]] bool load_stopping_table(const std::string& path, std::size_t joint_count,
                                       StoppingTable* out, std::string* error);

// Stopping time (s, reaction included) of table axis `axis` from `speed_fraction` of its
// maximum speed, never below the table: the larger of the time at the next lower speed point
// and the time at the next higher point with its braking part (time - `reaction_s`) scaled by
// speed / that point's speed (braking from a lower speed is no weaker on average; docs). Above
// the last point the whole time scales with the speed. 0 for speed <= 0 or an axis the table
// does not have. O(speed_count); no allocation, never fails.
double table_stopping_time_s(const StoppingTable& t, std::size_t axis, double speed_fraction,
                             double reaction_s);

}  // namespace hybridcell::safety
