#include "hybridcell/tracking/live_tracker.hpp"

#include <stdexcept>

#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/tracking/sphere_tracker.hpp"

namespace hybridcell::tracking {

struct LiveTracker::Impl {
  Impl(Calibration c, const TrackerConfig& t) : tracker(std::move(c), t) {}
  SphereTracker tracker;
  hw::SkeletonUdpReceiver receiver;
};

LiveTracker::LiveTracker(Calibration calibration, LiveTrackerConfig config, Publish publish,
                         LiveTrackerHooks hooks)
    : impl_(std::make_unique<Impl>(std::move(calibration), config.tracker)), publish_(std::move(publish)),
      hooks_(std::move(hooks)), config_(std::move(config)) {}

LiveTracker::~LiveTracker() {
  stop();
}

void LiveTracker::start() {
  if (thread_.joinable()) return;
  if (const auto s = impl_->receiver.open(config_.listen_address, config_.listen_port); s != hw::StreamStatus::kOk) {
    throw std::runtime_error("tracking: cannot listen for skeleton frames on " + config_.listen_address + ":" +
                             std::to_string(config_.listen_port) + ": " + hw::to_string(s) + " " +
                             impl_->receiver.last_error());
  }
  port_ = impl_->receiver.local_port();
  stop_ = false;
  thread_ = std::thread([this] { run(); });
}

void LiveTracker::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

protocol::HumanSpheres LiveTracker::latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

LiveTrackerCounters LiveTracker::counters() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return counters_;
}

void LiveTracker::run() {
  Impl& m = *impl_;
  const auto period_us = static_cast<std::uint64_t>(config_.max_publish_period_s * 1e6);
  std::uint64_t last_publish_us = 0;
  const auto publish = [&](std::uint64_t now_us) {
    const protocol::HumanSpheres& msg = m.tracker.spheres(now_us);
    if (publish_) publish_(msg, now_us);
    last_publish_us = now_us;
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = msg;
    ++counters_.published;
    counters_.humans = m.tracker.humans();
  };
  while (!stop_) {
    hw::SkeletonFrame frame;
    const std::uint64_t now_us = monotonic_us();
    const hw::StreamStatus s = m.receiver.poll(&frame);
    if (s == hw::StreamStatus::kOk) {
      const FrameStatus st = m.tracker.add_frame(frame, now_us);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++counters_.frames;
        if (st != FrameStatus::kOk) ++counters_.refused;
      }
      if (hooks_.on_frame) hooks_.on_frame(frame, st, now_us);
      publish(now_us);
    } else {
      if (s == hw::StreamStatus::kBadFrame) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++counters_.bad_datagrams;
        }
        if (hooks_.on_bad_datagram) hooks_.on_bad_datagram(m.receiver.last_error(), m.receiver.bad_frames());
      }
      if (now_us - last_publish_us > period_us) {
        publish(now_us);
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(500));
      }
    }
  }
}

}  // namespace hybridcell::tracking
