#include "hybridcell/safety/stopping_data.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "hybridcell/safety/kv_text.hpp"

namespace hybridcell::safety {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kTableCategories = 2;  // Annex B: stop categories 0 and 1

std::string line_of(KvDocument& doc, const std::string& key) {
  const KvEntry* e = doc.find(key);
  return e != nullptr ? "line " + std::to_string(e->line) + ": " : "";
}

// A list of whole percentages in (0, 100], strictly increasing.
bool get_percentages(KvDocument& doc, const std::string& key, std::size_t max_count,
                     std::array<double, kMaxStopSpeedPoints>* out, std::size_t* count,
                     std::string* e) {
  const KvEntry* entry = doc.find(key);
  if (entry == nullptr) {
    *e = "missing key '" + key + "'";
    return false;
  }
  // Count the values first: get_doubles wants the exact number.
  std::size_t n = 0;
  bool in_word = false;
  for (const char ch : entry->value) {
    const bool blank = ch == ' ' || ch == '\t';
    if (!blank && !in_word) ++n;
    in_word = !blank;
  }
  const std::string where = "line " + std::to_string(entry->line) + ": " + key;
  if (n < 1 || n > max_count) {
    *e = where + ": needs 1.." + std::to_string(max_count) + " values";
    return false;
  }
  if (!doc.get_doubles(key, std::span<double>(out->data(), n), e)) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = (*out)[i];
    if (v != std::floor(v) || v <= 0 || v > 100 || (i > 0 && v <= (*out)[i - 1])) {
      *e = where + ": whole percentages in (0, 100], increasing";
      return false;
    }
  }
  *count = n;
  return true;
}

// One row: `n` values at the speed points, positive (angles: >= 0), non-decreasing with speed.
bool get_row(KvDocument& doc, const std::string& key, std::size_t n, double hi,
             std::array<double, kMaxStopSpeedPoints>* row, std::string* e) {
  if (!doc.get_doubles(key, std::span<double>(row->data(), n), e)) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = (*row)[i];
    if (!(v >= 0) || v > hi || (i > 0 && v < (*row)[i - 1])) {
      *e = line_of(doc, key) + key + ": values in [0, " + std::to_string(static_cast<int>(hi)) +
           "], non-decreasing with the speed (a faster stop from a higher speed is a typo)";
      return false;
    }
  }
  return true;
}

}  // namespace

bool parse_stopping_table(std::string_view text, std::size_t joint_count, StoppingTable* out,
                          std::string* error) {
  KvDocument doc;
  if (!doc.parse(text, error)) return false;
  StoppingTable t;
  double axes = 0;
  if (!doc.get_double("axes", 1, static_cast<double>(std::min(joint_count, kMaxRobotJoints)),
                      &axes, error)) {
    return false;
  }
  if (axes != std::floor(axes)) {
    *error = line_of(doc, "axes") + "axes must be a whole number";
    return false;
  }
  t.axis_count = static_cast<std::size_t>(axes);
  std::array<double, kMaxStopSpeedPoints> speeds{}, payloads{}, extensions{};
  std::size_t payload_count = 0, extension_count = 0;
  if (!get_percentages(doc, "speeds_pct", kMaxStopSpeedPoints, &speeds, &t.speed_count, error) ||
      !get_percentages(doc, "payloads_pct", kMaxStopTableColumns, &payloads, &payload_count,
                       error) ||
      !get_percentages(doc, "extensions_pct", kMaxStopTableColumns, &extensions,
                       &extension_count, error)) {
    return false;
  }
  for (std::size_t i = 0; i < t.speed_count; ++i) t.speed_fraction[i] = speeds[i] / 100.0;
  const auto pct = [](double v) { return std::to_string(static_cast<int>(v)); };
  for (std::size_t c = 0; c < kTableCategories; ++c) {
    for (std::size_t a = 0; a < t.axis_count; ++a) {
      for (std::size_t p = 0; p < payload_count; ++p) {
        for (std::size_t x = 0; x < extension_count; ++x) {
          const std::string key = "stop" + std::to_string(c) + ".a" + std::to_string(a + 1) +
                                  ".p" + pct(payloads[p]) + ".e" + pct(extensions[x]) + ".";
          std::array<double, kMaxStopSpeedPoints> time{}, angle{};
          if (!get_row(doc, key + "time_s", t.speed_count, 10, &time, error) ||
              !get_row(doc, key + "angle_deg", t.speed_count, 720, &angle, error)) {
            return false;
          }
          for (std::size_t i = 0; i < t.speed_count; ++i) {
            if (!(time[i] > 0)) {
              *error = line_of(doc, key + "time_s");
              *error += key;
              *error += "time_s: times must be > 0";
              return false;
            }
            t.time_s[a][i] = std::max(t.time_s[a][i], time[i]);
            t.angle_rad[a][i] = std::max(t.angle_rad[a][i], angle[i] * kDeg);
          }
        }
      }
    }
  }
  if (const std::string unused = doc.first_unused(); !unused.empty()) {
    *error = unused;
    return false;
  }
  *out = t;
  return true;
}

bool load_stopping_table(const std::string& path, std::size_t joint_count, StoppingTable* out,
                         std::string* error) {
  std::string text;
  if (!read_text_file(path, &text, error)) return false;
  if (!parse_stopping_table(text, joint_count, out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

double table_stopping_time_s(const StoppingTable& t, std::size_t axis, double speed_fraction,
                             double reaction_s) {
  if (axis >= t.axis_count || t.speed_count == 0 || !(speed_fraction > 0)) return 0;
  const std::size_t n = t.speed_count;
  const std::array<double, kMaxStopSpeedPoints>& row = t.time_s[axis];
  const double last = t.speed_fraction[n - 1];
  // Beyond the table (a measured speed above the data sheet's 100 %): the whole time, reaction
  // included, grows with the speed, which covers any ramp of constant deceleration.
  if (speed_fraction >= last) return row[n - 1] * speed_fraction / last;
  std::size_t hi = 0;
  while (hi + 1 < n && t.speed_fraction[hi] < speed_fraction) ++hi;  // bounded by n
  const double lower = hi > 0 ? row[hi - 1] : 0.0;
  const double braking = std::max(row[hi] - reaction_s, 0.0);
  const double scaled = std::min(row[hi], reaction_s + braking * speed_fraction /
                                                          t.speed_fraction[hi]);
  return std::max(lower, scaled);
}

}  // namespace hybridcell::safety
