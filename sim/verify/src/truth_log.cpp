// Truth-line writer and parser, and the true body of the simulated worker.
#include "hybridcell/verify/truth_log.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "text_fields.hpp"

namespace hybridcell::verify {
namespace {

using hw::index;
using hw::Joint;

// P50 of adult men (DIN 33402-2, 18-65 years), girth / 2 pi or half a breadth, m, in
// hw::kBones order. docs/reliability.md ("Ground-truth checks") lists the dimension behind each.
constexpr std::array<double, hw::kBoneCount> kBoneRadiusM = {
    0.14, 0.16,                // waist girth 900 mm, chest girth 1000 mm
    0.06,                      // neck girth 390 mm
    0.06, 0.05, 0.045, 0.044,  // deltoid, upper arm 310 mm, forearm 280 mm, hand breadth 87 mm
    0.06, 0.05, 0.045, 0.044,  // right
    0.09, 0.09, 0.06,  0.05,   // hip (thigh root), thigh 560 mm, calf 370 mm, foot breadth 100 mm
    0.09, 0.09, 0.06,  0.05,   // right
};
constexpr double kHeadRadiusM = 0.10;  // half the head length (195 mm)
constexpr double kHandLengthM = 0.19;  // wrist crease to middle fingertip

constexpr double kMaxAbsCoordinateM = 100.0;
constexpr double kMaxRadiusM = 1.0;

bool is_wrist_hand(const hw::Bone& b) {
  return (b.parent == Joint::kWristLeft && b.child == Joint::kHandLeft) ||
         (b.parent == Joint::kWristRight && b.child == Joint::kHandRight);
}

}  // namespace

BodyCapsules body_capsules(const humans::Pose& pose) {
  BodyCapsules out{};
  for (std::size_t i = 0; i < hw::kBoneCount; ++i) {
    const hw::Bone& bone = hw::kBones[i];
    BodyCapsule& c = out[i];
    c.a = pose[index(bone.parent)];
    c.b = pose[index(bone.child)];
    c.radius_m = kBoneRadiusM[i];
    // Kinect's Hand joint is mid palm; the fingers reach a hand length from the wrist.
    const Eigen::Vector3d d = c.b - c.a;
    const double len = d.norm();
    if (is_wrist_hand(bone) && len > 1e-6 && len < kHandLengthM)
      c.b = c.a + d * (kHandLengthM / len);
  }
  out[hw::kBoneCount].a = pose[index(Joint::kHead)];
  out[hw::kBoneCount].b = pose[index(Joint::kHead)];
  out[hw::kBoneCount].radius_m = kHeadRadiusM;
  return out;
}

void append_truth_line(double t_s, std::uint32_t person, const BodyCapsule* capsules,
                       std::size_t count, std::string* out) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "truth t=%.6f person=%u capsules=", t_s, person);
  out->append(buf);
  for (std::size_t i = 0; i < count; ++i) {
    const BodyCapsule& c = capsules[i];
    std::snprintf(buf, sizeof buf, "%s%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", i == 0 ? "" : ";",
                  c.a.x(), c.a.y(), c.a.z(), c.b.x(), c.b.y(), c.b.z(), c.radius_m);
    out->append(buf);
  }
  out->push_back('\n');
}

bool parse_truth_line(std::string_view line, TruthSample* out, std::string* error) {
  Fields f;
  if (!split_fields(line, "truth", {"t", "person", "capsules"}, &f, error)) return false;
  if (!parse_double(f.value("t"), &out->t_s) || !std::isfinite(out->t_s) || out->t_s < 0) {
    *error = "t is not a non-negative number: '" + std::string(f.value("t")) + "'";
    return false;
  }
  if (!parse_u32(f.value("person"), &out->person)) {
    *error = "person is not an id: '" + std::string(f.value("person")) + "'";
    return false;
  }
  out->capsules.clear();
  std::string_view rest = f.value("capsules");
  while (!rest.empty()) {
    if (out->capsules.size() == kMaxCapsulesPerLine) {
      *error = "more than " + std::to_string(kMaxCapsulesPerLine) + " capsules";
      return false;
    }
    const std::size_t semi = rest.find(';');
    const std::string_view item = rest.substr(0, semi);
    rest = semi == std::string_view::npos ? std::string_view{} : rest.substr(semi + 1);
    std::array<double, 7> v{};
    if (!parse_doubles(item, v.data(), v.size())) {
      *error = "capsule " + std::to_string(out->capsules.size() + 1) +
               " is not 7 comma-separated numbers: '" + std::string(item) + "'";
      return false;
    }
    for (std::size_t k = 0; k < 6; ++k) {
      if (!(std::fabs(v[k]) <= kMaxAbsCoordinateM)) {
        *error = "capsule " + std::to_string(out->capsules.size() + 1) +
                 " has an absurd coordinate (beyond 100 m or not finite)";
        return false;
      }
    }
    if (!(v[6] >= 0 && v[6] <= kMaxRadiusM)) {
      *error = "capsule " + std::to_string(out->capsules.size() + 1) + " radius outside [0, 1] m";
      return false;
    }
    out->capsules.push_back(
        {Eigen::Vector3d(v[0], v[1], v[2]), Eigen::Vector3d(v[3], v[4], v[5]), v[6]});
  }
  if (out->capsules.empty()) {
    *error = "no capsules";
    return false;
  }
  return true;
}

bool parse_truth_log(std::string_view text, TruthLog* out, std::string* error) {
  out->samples.clear();
  error->clear();
  std::map<std::uint32_t, double> last_t;
  std::size_t line_no = 0;
  std::string why;
  for_each_line(text, [&](std::string_view line) {
    ++line_no;
    if (!error->empty()) return;
    if (line.empty() || line.front() == '#') return;
    TruthSample s;
    if (!parse_truth_line(line, &s, &why)) {
      *error = "line " + std::to_string(line_no) + ": " + why;
      return;
    }
    const auto it = last_t.find(s.person);
    if (it != last_t.end() && !(s.t_s > it->second)) {
      *error = "line " + std::to_string(line_no) + ": time does not increase for person " +
               std::to_string(s.person);
      return;
    }
    last_t[s.person] = s.t_s;
    out->samples.push_back(std::move(s));
  });
  if (!error->empty()) return false;
  if (out->samples.empty()) {
    *error = "no truth samples";
    return false;
  }
  return true;
}

bool load_truth_log(const std::string& path, TruthLog* out, std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  std::stringstream ss;
  ss << in.rdbuf();
  if (!parse_truth_log(ss.str(), out, error)) {
    *error = path + ": " + *error;
    return false;
  }
  return true;
}

}  // namespace hybridcell::verify
