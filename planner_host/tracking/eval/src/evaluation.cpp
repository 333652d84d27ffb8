#include "hybridcell/tracking/evaluation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "hybridcell/tracking/calibration_eval.hpp"
#include "hybridcell/tracking/sphere_model.hpp"

namespace hybridcell::tracking {
namespace {

double median_error(const TrackView& v, const humans::Pose& truth) {
  std::array<double, hw::kJointCount> d{};
  for (std::size_t j = 0; j < hw::kJointCount; ++j) d[j] = (v.position[j] - truth[j]).norm();
  std::nth_element(d.begin(), d.begin() + hw::kJointCount / 2, d.end());
  return d[hw::kJointCount / 2];
}

bool inside_any(const protocol::Human& h, const Eigen::Vector3d& p) {
  for (std::size_t s = 0; s < h.sphere_count; ++s) {
    const protocol::Sphere& sp = h.spheres[s];
    const Eigen::Vector3d c(sp.x, sp.y, sp.z);
    if ((p - c).norm() <= static_cast<double>(sp.radius)) return true;
  }
  return false;
}

struct Accumulator {
  double sq = 0;
  double max = 0;
  std::size_t joints = 0;
  std::size_t tracked = 0;
  std::size_t instants = 0;
  std::size_t covered = 0;
  std::size_t points = 0;
  int switches = 0;
  int last_id = -1;
};

}  // namespace

humans::Scene benchmark_scene(int sensors, std::uint64_t seed,
                              const std::shared_ptr<const humans::KinectClip>& walker,
                              const std::shared_ptr<const humans::KinectClip>& boxer) {
  humans::Scene scene = walking_scene(sensors, seed, walker);
  humans::Placement b;
  b.position_m = {0.3, 0.8};
  b.yaw_rad = -M_PI / 2;
  scene.add_person(std::make_shared<humans::ClipPerformer>(boxer, b));
  return scene;
}

Calibration nominal_calibration(const humans::Scene& scene, const EvalConfig& config) {
  Calibration c;
  for (const humans::NominalPose& n :
       scene.nominal_poses(config.calibration_error_m, config.calibration_error_rad, config.seed)) {
    SensorPose p;
    p.sensor_id = n.sensor_id;
    p.name = "kinect" + std::to_string(n.sensor_id);
    p.cell_from_sensor = n.cell_from_sensor;
    c.sensors.push_back(p);
  }
  return c;
}

EvalResult evaluate(humans::Scene& scene, double duration_s, const TrackerConfig& tracker_config,
                    const EvalConfig& config) {
  HumanTracker tracker(nominal_calibration(scene, config), tracker_config.fusion);
  const std::vector<humans::Delivery> deliveries = scene.run(duration_s);
  const std::size_t people = scene.truth(0).size();
  std::vector<Accumulator> acc(people);
  std::vector<double> frame_us;
  std::vector<double> add_us;
  std::vector<double> publish_us;
  frame_us.reserve(deliveries.size());
  add_us.reserve(deliveries.size());
  publish_us.reserve(deliveries.size());
  FusedHumans fused;
  protocol::HumanSpheres spheres;
  double age_sum = 0;
  std::size_t age_n = 0;
  double next_eval = config.warmup_s;
  std::vector<double> estimates;  // per instant with an estimate
  std::vector<double> beyond;     // per scored joint: true error beyond the sigma padding
  std::size_t scored_instants = 0;
  std::size_t within_estimate = 0;
  using Clock = std::chrono::steady_clock;

  const auto score = [&](double t_eval) {
    tracker.snapshot(static_cast<std::uint64_t>(std::llround(t_eval * 1e6)), &fused);
    make_human_spheres(fused, tracker_config.spheres, &spheres);
    age_sum += t_eval - static_cast<double>(fused.capture_time_us) * 1e-6;
    ++age_n;
    ++scored_instants;
    if (fused.uncertainty_m > 0) estimates.push_back(fused.uncertainty_m);
    const std::vector<humans::Pose> truth =
        scene.truth(static_cast<double>(fused.state_time_us) * 1e-6);
    for (std::size_t p = 0; p < people; ++p) {
      Accumulator& a = acc[p];
      ++a.instants;
      std::size_t best = fused.count;
      double best_err = config.match_max_m;
      for (std::size_t k = 0; k < fused.count; ++k) {
        const TrackView& v = fused.tracks[k];
        if (v.state == protocol::TrackingState::kLost ||
            v.state == protocol::TrackingState::kImplausible) {
          continue;
        }
        const double e = median_error(v, truth[p]);
        if (e < best_err) {
          best_err = e;
          best = k;
        }
      }
      if (best == fused.count) continue;
      const TrackView& v = fused.tracks[best];
      ++a.tracked;
      if (a.last_id >= 0 && a.last_id != v.id) ++a.switches;
      a.last_id = v.id;
      for (std::size_t j = 0; j < hw::kJointCount; ++j) {
        const double e = (v.position[j] - truth[p][j]).norm();
        a.sq += e * e;
        a.max = std::max(a.max, e);
        ++a.joints;
        const double pad = std::min(tracker_config.spheres.pad_sigmas * v.sigma_m[j],
                                    tracker_config.spheres.max_pad_m);
        beyond.push_back(std::max(0.0, e - pad));
        if (e <= pad + fused.uncertainty_m) ++within_estimate;
      }
      const protocol::Human& h = spheres.humans[std::min(best, protocol::kMaxHumans - 1)];
      for (const hw::Bone& b : hw::kBones) {
        for (int i = 0; i < config.points_per_bone; ++i) {
          const double s = static_cast<double>(i) / (config.points_per_bone - 1);
          const Eigen::Vector3d q =
              truth[p][hw::index(b.parent)] * (1 - s) + truth[p][hw::index(b.child)] * s;
          ++a.points;
          if (inside_any(h, q)) ++a.covered;
        }
      }
    }
  };

  for (const humans::Delivery& d : deliveries) {
    while (next_eval <= d.arrival_s) {
      score(next_eval);
      next_eval += config.period_s;
    }
    const auto start = Clock::now();
    const auto now_us = static_cast<std::uint64_t>(std::llround(d.arrival_s * 1e6));
    (void)tracker.add_frame(d.frame, now_us);
    const auto added = Clock::now();
    tracker.snapshot(now_us, &fused);
    make_human_spheres(fused, tracker_config.spheres, &spheres);
    const auto published = Clock::now();
    frame_us.push_back(std::chrono::duration<double, std::micro>(published - start).count());
    add_us.push_back(std::chrono::duration<double, std::micro>(added - start).count());
    publish_us.push_back(std::chrono::duration<double, std::micro>(published - added).count());
  }

  EvalResult r;
  r.deliveries = deliveries.size();
  r.instants = people > 0 ? acc[0].instants : 0;
  double sq = 0;
  std::size_t joints = 0;
  std::size_t covered = 0;
  std::size_t points = 0;
  for (const Accumulator& a : acc) {
    PersonScore s;
    s.rms_m = a.joints > 0 ? std::sqrt(a.sq / static_cast<double>(a.joints)) : 0;
    s.max_error_m = a.max;
    s.tracked_share = a.instants > 0 ? static_cast<double>(a.tracked) / static_cast<double>(a.instants) : 0;
    s.coverage = a.points > 0 ? static_cast<double>(a.covered) / static_cast<double>(a.points) : 0;
    s.id_switches = a.switches;
    r.people.push_back(s);
    r.tracked_share += s.tracked_share / static_cast<double>(people);
    sq += a.sq;
    joints += a.joints;
    covered += a.covered;
    points += a.points;
  }
  r.rms_m = joints > 0 ? std::sqrt(sq / static_cast<double>(joints)) : 0;
  r.coverage = points > 0 ? static_cast<double>(covered) / static_cast<double>(points) : 0;
  if (!frame_us.empty()) {
    double sum = 0;
    for (double f : frame_us) sum += f;
    r.frame_us_mean = sum / static_cast<double>(frame_us.size());
    std::sort(frame_us.begin(), frame_us.end());
    r.frame_us_median = frame_us[frame_us.size() / 2];
    r.frame_us_p99 = frame_us[std::min(frame_us.size() - 1, frame_us.size() * 99 / 100)];
    const auto median = [](std::vector<double>& v) {
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      return v[v.size() / 2];
    };
    r.add_us_median = median(add_us);
    r.publish_us_median = median(publish_us);
  }
  r.data_age_ms = age_n > 0 ? 1e3 * age_sum / static_cast<double>(age_n) : 0;
  const auto percentile = [](std::vector<double>& v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  if (!estimates.empty()) r.uncertainty_m_median = percentile(estimates, 0.5);
  r.uncertainty_share = scored_instants > 0 ? static_cast<double>(estimates.size()) /
                                                  static_cast<double>(scored_instants)
                                            : 0;
  if (!beyond.empty()) {
    const auto joints_scored = static_cast<double>(beyond.size());
    r.uncertainty_cover = static_cast<double>(within_estimate) / joints_scored;
    r.sigma_cover =
        static_cast<double>(std::count(beyond.begin(), beyond.end(), 0.0)) / joints_scored;
    r.beyond_pad_p95_m = percentile(beyond, 0.95);
  }
  return r;
}

}  // namespace hybridcell::tracking
