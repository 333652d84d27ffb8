// Joint RMS of the tracker fed a list of deliveries (arrival order), against a simulated cell's
// ground truth: the part of tracking::evaluate the namespace test needs, on deliveries that came
// over the network (some lost, stamps clock-corrected) instead of Scene::run's own. One person
// (the boxer of test::boxer_scene). Allocates; a test helper.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/fusion.hpp"

namespace hybridcell::test {

struct ReplayScore {
  double rms_m = 0;      // fused joints vs truth at the state time, over tracked instants
  double max_age_s = 0;  // evaluation time minus the fused capture time, worst instant
  std::size_t instants = 0, tracked = 0;
  std::size_t stale = 0;  // instants whose data age exceeds safety_mcu's 100 ms watchdog
};

// Scores at 30 Hz over [from_s, to_s) (scene time, s); deliveries after to_s are ignored.
inline ReplayScore replay_score(const humans::Scene& scene, std::vector<humans::Delivery> ds,
                                double from_s, double to_s) {
  std::stable_sort(ds.begin(), ds.end(), [](const humans::Delivery& a, const humans::Delivery& b) {
    return a.arrival_s < b.arrival_s;
  });
  const tracking::EvalConfig eval;
  tracking::HumanTracker tracker(tracking::nominal_calibration(scene, eval),
                                 tracking::TrackerConfig{}.fusion);
  const auto us = [](double s) { return static_cast<std::uint64_t>(std::llround(s * 1e6)); };
  ReplayScore r;
  double sq = 0;
  std::size_t joints = 0;
  tracking::FusedHumans f;
  const auto score = [&](double t) {
    tracker.snapshot(us(t), &f);
    ++r.instants;
    const double age_s = t - static_cast<double>(f.capture_time_us) * 1e-6;
    r.max_age_s = std::max(r.max_age_s, age_s);
    if (age_s > 0.1) ++r.stale;
    const humans::Pose truth = scene.truth(static_cast<double>(f.state_time_us) * 1e-6)[0];
    const tracking::TrackView* best = nullptr;
    double best_err = eval.match_max_m;
    for (std::size_t k = 0; k < f.count; ++k) {
      const tracking::TrackView& v = f.tracks[k];
      if (v.state == protocol::TrackingState::kLost ||
          v.state == protocol::TrackingState::kImplausible) {
        continue;
      }
      double e = 0;
      for (std::size_t j = 0; j < hw::kJointCount; ++j) e += (v.position[j] - truth[j]).norm();
      if (e / hw::kJointCount < best_err) {
        best_err = e / hw::kJointCount;
        best = &v;
      }
    }
    if (best == nullptr) return;
    ++r.tracked;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      sq += (best->position[j] - truth[j]).squaredNorm();
      ++joints;
    }
  };
  double next = from_s;
  for (const humans::Delivery& d : ds) {
    for (; next <= d.arrival_s && next < to_s; next += 1.0 / 30) score(next);
    if (d.arrival_s >= to_s) break;
    (void)tracker.add_frame(d.frame, us(d.arrival_s));
  }
  r.rms_m = joints > 0 ? std::sqrt(sq / static_cast<double>(joints)) : 0;
  return r;
}

}  // namespace hybridcell::test
