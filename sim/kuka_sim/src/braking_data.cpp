#include "hybridcell/sim/braking_data.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "hybridcell/safety/kv_text.hpp"

namespace hybridcell::sim {

bool parse_braking_data(std::string_view text, BrakingData* out, std::string* error) {
  safety::KvDocument doc;
  if (!doc.parse(text, error)) return false;
  BrakingData d;
  double axes = 0;
  if (!doc.get_double("axes", 1, safety::kMaxRobotJoints, &axes, error)) return false;
  d.axis_count = static_cast<std::size_t>(axes);
  const safety::KvEntry* speeds = doc.find("speeds_pct");
  if (speeds == nullptr) {
    *error = "missing required key 'speeds_pct'";
    return false;
  }
  std::size_t n = 0;
  bool in_word = false;
  for (const char ch : speeds->value) {
    const bool blank = ch == ' ' || ch == '\t';
    if (!blank && !in_word) ++n;
    in_word = !blank;
  }
  const std::string where = "line " + std::to_string(speeds->line) + ": speeds_pct";
  if (axes != std::floor(axes) || n < 1 || n > kMaxBrakingPoints) {
    *error = where + ": 1.." + std::to_string(kMaxBrakingPoints) + " values (and whole axes)";
    return false;
  }
  d.speed_count = n;
  if (!doc.get_doubles("speeds_pct", std::span<double>(d.speed_fraction.data(), n), error)) {
    return false;
  }
  for (std::size_t i = 0; i < n; ++i) {
    d.speed_fraction[i] /= 100.0;
    if (!(d.speed_fraction[i] > 0) || d.speed_fraction[i] > 1 ||
        (i > 0 && d.speed_fraction[i] <= d.speed_fraction[i - 1])) {
      *error = where + ": percentages in (0, 100], increasing";
      return false;
    }
  }
  for (int c = 1; c <= 2; ++c) {
    for (std::size_t a = 0; a < d.axis_count; ++a) {
      const std::string key = "stop" + std::to_string(c) + ".a" + std::to_string(a + 1) + ".time_s";
      auto& row = d.time_s[static_cast<std::size_t>(c - 1)][a];
      if (!doc.get_doubles(key, std::span<double>(row.data(), n), error)) return false;
      for (std::size_t i = 0; i < n; ++i) {
        if (!(row[i] > 0) || row[i] > 10 || (i > 0 && row[i] < row[i - 1])) {
          *error = "line " + std::to_string(doc.find(key)->line) + ": " + key +
                   ": times in (0, 10] s, non-decreasing with the speed";
          return false;
        }
      }
    }
  }
  if (const std::string unused = doc.first_unused(); !unused.empty()) {
    *error = unused;
    return false;
  }
  *out = d;
  return true;
}

bool load_braking_data(const std::string& path, BrakingData* out, std::string* error) {
  std::string text;
  if (!safety::read_text_file(path, &text, error)) return false;
  if (!parse_braking_data(text, out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

double axis_braking_time_s(const BrakingData& d, int category, std::size_t axis,
                           double speed_fraction) {
  if (category < 1 || category > 2 || axis >= d.axis_count || d.speed_count == 0 ||
      !(speed_fraction > 0)) {
    return 0.0;
  }
  const auto& row = d.time_s[static_cast<std::size_t>(category - 1)][axis];
  const std::size_t n = d.speed_count;
  if (speed_fraction >= d.speed_fraction[n - 1]) {
    return row[n - 1] * speed_fraction / d.speed_fraction[n - 1];
  }
  double p0 = 0.0, t0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (speed_fraction <= d.speed_fraction[i]) {
      return t0 + (row[i] - t0) * (speed_fraction - p0) / (d.speed_fraction[i] - p0);
    }
    p0 = d.speed_fraction[i];
    t0 = row[i];
  }
  return row[n - 1];
}

const char* default_braking_file() { return HC_KUKA_SIM_BRAKING_FILE; }

}  // namespace hybridcell::sim
