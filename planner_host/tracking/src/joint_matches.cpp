#include "hybridcell/tracking/joint_matches.hpp"

#include <algorithm>
#include <array>
#include <optional>

namespace hybridcell::tracking {
namespace {

using hw::JointState;

// One body of B at A's capture time: joints TRACKED in both bracketing frames, interpolated.
struct Interpolated {
  std::array<Eigen::Vector3d, hw::kJointCount> p;
  std::array<bool, hw::kJointCount> ok{};
};

Eigen::Vector3d vec(const hw::JointSample& s) {
  return {s.position_m[0], s.position_m[1], s.position_m[2]};
}

std::optional<Interpolated> interpolate(const hw::Body& b0, const hw::SkeletonFrame& f1, double s) {
  for (std::size_t k = 0; k < f1.body_count; ++k) {
    const hw::Body& b1 = f1.bodies[k];
    if (b1.body_id != b0.body_id) continue;
    Interpolated out;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      out.ok[j] =
          b0.joints[j].state == JointState::kTracked && b1.joints[j].state == JointState::kTracked;
      if (out.ok[j]) out.p[j] = (1 - s) * vec(b0.joints[j]) + s * vec(b1.joints[j]);
    }
    return out;
  }
  return std::nullopt;  // B lost or re-identified the body between its two frames
}

// Median distance between A's tracked joints and B's interpolated ones mapped into A.
double median_gap(const hw::Body& a, const Interpolated& b, const Eigen::Isometry3d& a_from_b) {
  std::array<double, hw::kJointCount> d{};
  std::size_t n = 0;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    if (a.joints[j].state == JointState::kTracked && b.ok[j])
      d[n++] = (vec(a.joints[j]) - a_from_b * b.p[j]).norm();
  }
  if (n == 0) return 1e9;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   d.begin() + static_cast<std::ptrdiff_t>(n));
  return d[n / 2];
}

void append(const hw::Body& a, const Interpolated& b, std::uint64_t t_us,
            std::vector<JointMatch>* out) {
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    if (a.joints[j].state != JointState::kTracked || !b.ok[j]) continue;
    out->push_back({vec(a.joints[j]), b.p[j], t_us, static_cast<std::uint8_t>(j)});
  }
}

}  // namespace

int match_joints(const std::vector<hw::SkeletonFrame>& a, const std::vector<hw::SkeletonFrame>& b,
                 const Eigen::Isometry3d* a_from_b, const MatchConfig& config,
                 std::vector<JointMatch>* out) {
  const auto max_bracket_us = static_cast<std::uint64_t>(config.max_bracket_s * 1e6);
  int frames = 0;
  std::size_t j = 0;
  for (const hw::SkeletonFrame& fa : a) {
    while (j + 1 < b.size() && b[j + 1].capture_time_us <= fa.capture_time_us) ++j;
    if (j + 1 >= b.size() || b[j].capture_time_us > fa.capture_time_us) continue;
    const hw::SkeletonFrame& f0 = b[j];
    const hw::SkeletonFrame& f1 = b[j + 1];
    const std::uint64_t span = f1.capture_time_us - f0.capture_time_us;
    if (span == 0 || span > max_bracket_us) continue;
    const double s =
        static_cast<double>(fa.capture_time_us - f0.capture_time_us) / static_cast<double>(span);
    const std::size_t before = out->size();
    if (a_from_b == nullptr) {
      if (fa.body_count != 1 || f0.body_count != 1 || f1.body_count != 1) continue;
      if (auto ib = interpolate(f0.bodies[0], f1, s))
        append(fa.bodies[0], *ib, fa.capture_time_us, out);
    } else {
      std::array<std::optional<Interpolated>, hw::kMaxBodiesPerFrame> ib;
      for (std::size_t k = 0; k < f0.body_count; ++k) ib[k] = interpolate(f0.bodies[k], f1, s);
      for (std::size_t i = 0; i < fa.body_count; ++i) {
        double best = config.max_pair_m;
        const Interpolated* pick = nullptr;
        for (std::size_t k = 0; k < f0.body_count; ++k) {
          if (!ib[k]) continue;
          const double g = median_gap(fa.bodies[i], *ib[k], *a_from_b);
          if (g < best) {
            best = g;
            pick = &*ib[k];
          }
        }
        if (pick != nullptr) append(fa.bodies[i], *pick, fa.capture_time_us, out);
      }
    }
    if (out->size() > before) ++frames;
  }
  return frames;
}

}  // namespace hybridcell::tracking
