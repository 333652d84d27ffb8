// The only translation unit of hw_adapters/host that includes PCL.
#include "hybridcell/hw/depth_camera.hpp"

#include <pcl/io/openni2_grabber.h>
#include <pcl/point_types.h>

#include <cmath>
#include <ctime>
#include <mutex>

namespace hybridcell::hw {
namespace {

// protocol/clock.hpp's clock (CLOCK_MONOTONIC µs), written out: hc_hw_depth links PCL only,
// not the protocol library.
std::uint64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000ULL +
         static_cast<std::uint64_t>(ts.tv_nsec / 1000);
}

}  // namespace

const char* to_string(DepthStatus s) {
  switch (s) {
    case DepthStatus::kOk: return "ok";
    case DepthStatus::kNoDevice: return "no depth device";
    case DepthStatus::kDeviceError: return "depth device error";
    case DepthStatus::kNotOpen: return "not open";
    case DepthStatus::kNoData: return "no cloud yet";
  }
  return "invalid";
}

struct DepthCamera::Impl {
  std::unique_ptr<pcl::io::OpenNI2Grabber> grabber;
  std::mutex mutex;
  DepthCloud newest;
  bool has_cloud = false;

  void on_cloud(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& cloud) {
    DepthCloud c;
    c.capture_time_us = monotonic_us();
    c.points.reserve(cloud->size());
    for (const auto& p : *cloud) {
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) c.points.push_back({p.x, p.y, p.z});
    }
    const std::lock_guard<std::mutex> lock(mutex);
    c.sequence = newest.sequence + 1;
    newest = std::move(c);
    has_cloud = true;
  }
};

DepthCamera::DepthCamera() : impl_(std::make_unique<Impl>()) {}
DepthCamera::~DepthCamera() { close(); }

DepthStatus DepthCamera::open(const std::string& device, std::string* error) {
  close();
  try {
    impl_->grabber = std::make_unique<pcl::io::OpenNI2Grabber>(device);
    const std::function<void(const pcl::PointCloud<pcl::PointXYZ>::ConstPtr&)> cb =
        [this](const pcl::PointCloud<pcl::PointXYZ>::ConstPtr& c) { impl_->on_cloud(c); };
    impl_->grabber->registerCallback(cb);
    impl_->grabber->start();
  } catch (const pcl::IOException& e) {
    impl_->grabber.reset();
    *error = "OpenNI2 device \"" + device + "\": " + e.detailedMessage();
    // PCL reports a missing device through the same exception type as other driver failures.
    const std::string what = e.detailedMessage();
    const bool missing = what.find("No devices") != std::string::npos ||
                         what.find("no device") != std::string::npos ||
                         what.find("not found") != std::string::npos ||
                         what.find("connected") != std::string::npos;
    return missing ? DepthStatus::kNoDevice : DepthStatus::kDeviceError;
  } catch (const std::exception& e) {
    impl_->grabber.reset();
    *error = "OpenNI2 device \"" + device + "\": " + e.what();
    return DepthStatus::kDeviceError;
  }
  return DepthStatus::kOk;
}

void DepthCamera::close() {
  if (impl_ && impl_->grabber) {
    try {
      impl_->grabber->stop();
    } catch (const std::exception&) {
      // Stopping a failed device must not throw out of a destructor.
    }
    impl_->grabber.reset();
  }
}

DepthStatus DepthCamera::latest(DepthCloud* out) {
  if (!impl_->grabber) return DepthStatus::kNotOpen;
  const std::lock_guard<std::mutex> lock(impl_->mutex);
  if (!impl_->has_cloud) return DepthStatus::kNoData;
  *out = impl_->newest;
  return DepthStatus::kOk;
}

}  // namespace hybridcell::hw
