// The control points' depth scans over DDS (issue 25, docs/distributed.md): planner_host with
// --dds-scans asks a control point's depth node (scan_node) on rt/hybridcell/<cp>/scan_request
// and collects its answer from rt/hybridcell/<cp>/depth_scans (scan_topic.hpp), instead of the
// scan channel's TCP request (scan_client.hpp). Same answer: one cloud per frame and sensor, with
// the sensor's origin.
//
// Owns its participant. request() is for one thread at a time (the parts station's scan thread):
// it blocks until the whole answer is in or `timeout_ms` has passed, and returns an error value
// naming the control point and the problem (no depth node matched, a node's own error, a timeout
// with k of n frames, a malformed cloud); it never throws. Samples of older requests are dropped.
// Allocates the answer's clouds. The constructor throws dds::DdsError naming the entity, or
// std::invalid_argument for a control point name that cannot be a topic component.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hybridcell::dds_input {

struct DdsScanFrame {
  std::vector<Eigen::Vector3d> points;  // finite points, m, the frame the node's cloud has
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // the sensor's origin in that frame
  std::size_t dropped_non_finite = 0;
};

struct DdsScanAnswer {
  std::vector<DdsScanFrame> frames;  // index order (frame-major, as the node sent them)
  std::string error;                 // names the control point and the problem
  [[nodiscard]] bool ok() const { return error.empty() && !frames.empty(); }
};

class DdsScanSource {
 public:
  DdsScanSource(std::uint32_t domain_id, const std::vector<std::string>& control_points);
  ~DdsScanSource();
  DdsScanSource(const DdsScanSource&) = delete;
  DdsScanSource& operator=(const DdsScanSource&) = delete;

  // `frames`: 1..dds::kMaxScanFrames.
  [[nodiscard]] DdsScanAnswer request(const std::string& cp, int frames, int timeout_ms);
  [[nodiscard]] std::uint64_t stale_samples() const { return stale_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint32_t seq_ = 0;
  std::uint64_t stale_ = 0;
};

}  // namespace hybridcell::dds_input
