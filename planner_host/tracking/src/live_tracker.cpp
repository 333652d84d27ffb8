#include "hybridcell/tracking/live_tracker.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/tracking/knock_guard.hpp"
#include "hybridcell/tracking/sphere_tracker.hpp"

namespace hybridcell::tracking {

struct LiveTracker::Impl {
  Impl(Calibration c, const TrackerConfig& t)
      : guard(t.calibration_check.enabled ? std::make_unique<KnockGuard>(c, t.calibration_check)
                                          : nullptr),
        tracker(std::move(c), t) {}
  std::unique_ptr<KnockGuard> guard;  // null with calibration_check.enabled = false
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
  if (impl_->guard) check_thread_ = std::thread([this] { run_check(); });
}

void LiveTracker::stop() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  if (check_thread_.joinable()) check_thread_.join();
}

void LiveTracker::run_check() {
  KnockGuard& guard = *impl_->guard;
  const auto period = std::chrono::microseconds(
      static_cast<std::int64_t>(std::llround(guard.config().period_s * 1e6)));
  auto next = std::chrono::steady_clock::now() + period;
  while (!stop_) {
    // Short sleeps so that stop() is never kept waiting for a whole period.
    if (std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    next += period;
    const std::uint64_t now_us = monotonic_us();
    for (const KnockReport& r : guard.check(now_us)) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++counters_.knocked_sensors;
      }
      if (hooks_.on_knock) hooks_.on_knock(r, now_us);
    }
  }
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
      const bool excluded = m.guard && m.guard->excluded(frame.sensor_id);
      const FrameStatus st = excluded ? FrameStatus::kExcluded : m.tracker.add_frame(frame, now_us);
      if (st == FrameStatus::kOk && m.guard) m.guard->offer(frame);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ++counters_.frames;
        if (st != FrameStatus::kOk) ++counters_.refused;
        if (excluded) ++counters_.excluded;
      }
      if (hooks_.on_frame) hooks_.on_frame(frame, st, now_us);
      // An excluded frame changes no track: the spheres go out at the period as without input.
      if (!excluded || now_us - last_publish_us > period_us) publish(now_us);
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
