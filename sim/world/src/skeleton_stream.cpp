#include "hybridcell/world/skeleton_stream.hpp"

#include <algorithm>
#include <array>
#include <random>

#include "hybridcell/verify/truth_log.hpp"

namespace hybridcell::world {

std::vector<humans::KinectConfig> kinect_configs(const WorldConfig& config, double t0_s, std::uint64_t seed) {
  std::vector<humans::KinectConfig> out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> phase(0.0, 1.0 / 30.0);
  for (std::size_t i = 0; i < config.skeleton_sensors.size(); ++i) {
    humans::KinectConfig c;
    c.sensor_id = static_cast<std::uint16_t>(config.skeleton_sensors[i].id);
    c.cell_from_sensor = config.skeleton_sensors[i].cell_from_sensor;
    c.phase_s = t0_s + phase(rng);
    // Each bridge and cable its own latency, 50-80 ms: a fifth and sixth sensor at 90 and 100 ms
    // (+-10 ms jitter) made a worker seen by them alone older than safety_mcu's 100 ms watchdog
    // on arrival, a STOP at every pick at the bin (where only they see the worker).
    c.latency_s = 0.05 + 0.01 * static_cast<double>(i % 4);
    c.seed = seed * 1000 + i + 1;
    out.push_back(c);
  }
  return out;
}

SkeletonStream::SkeletonStream(std::vector<humans::KinectConfig> sensors, const humans::Performer* person,
                               hw::SkeletonUdpSender* sender, std::FILE* truth)
    : person_(person), sender_(sender), truth_(truth) {
  for (const auto& c : sensors) sensors_.emplace_back(c);
}

bool SkeletonStream::route(std::uint16_t sensor_id, hw::SkeletonUdpSender* sender) {
  if (route_count_ == kMaxRoutes) return false;
  route_sensor_[route_count_] = sensor_id;
  route_sender_[route_count_] = sender;
  ++route_count_;
  return true;
}

void SkeletonStream::poll(double now_s) {
  // Captures in time order across sensors, so the truth log's time increases.
  for (;;) {
    humans::VirtualKinect* next = nullptr;
    for (auto& s : sensors_) {
      if (s.next_capture_s() <= now_s && (next == nullptr || s.next_capture_s() < next->next_capture_s())) next = &s;
    }
    if (next == nullptr) break;
    const double t = next->next_capture_s();
    const std::array<humans::Pose, 1> people{person_->pose_at(t)};
    if (truth_ != nullptr && t > last_truth_s_) {
      const verify::BodyCapsules body = verify::body_capsules(people[0]);
      line_.clear();
      verify::append_truth_line(t, 1, body.data(), body.size(), &line_);
      std::fwrite(line_.data(), 1, line_.size(), truth_);
      last_truth_s_ = t;
      ++stats_.truth_lines;
    }
    ++stats_.captured;
    if (auto d = next->capture(people)) {
      const auto at = std::upper_bound(pending_.begin(), pending_.end(), d->arrival_s,
                                       [](double a, const humans::Delivery& x) { return a < x.arrival_s; });
      pending_.insert(at, *d);
    }
  }
  while (!pending_.empty() && pending_.front().arrival_s <= now_s) {
    const hw::SkeletonFrame& frame = pending_.front().frame;
    hw::SkeletonUdpSender* to = sender_;
    for (std::size_t r = 0; r < route_count_; ++r) {
      if (route_sensor_[r] == frame.sensor_id) to = route_sender_[r];
    }
    if (to->send(frame) == hw::StreamStatus::kOk)
      ++stats_.sent;
    else ++stats_.send_errors;
    pending_.pop_front();
  }
  if (truth_ != nullptr) std::fflush(truth_);
}

}  // namespace hybridcell::world
