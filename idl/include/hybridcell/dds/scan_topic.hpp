// The control points' depth scans on DDS (docs/distributed.md, topic table): the host's request
// on rt/hybridcell/<cp>/scan_request and the depth node's answer on rt/hybridcell/<cp>/depth_scans
// (hybridcell_msgs/msg/DepthScan.idl, a sensor_msgs/PointCloud2 per frame and sensor), and the
// conversion between a cloud of points and the sample.
//
// QoS: reliable both ways (a scan decides what the cell does next; a lost frame would have to be
// asked for again), volatile (an old answer is no use to a new request), keep-last deep enough for
// one whole answer (kMaxScanAnswer samples). A reliable write blocks for at most 1 s when a reader
// lags; the host's request then times out (its own timeout), it never hangs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell_msgs/msg/DepthScan.h"

namespace hybridcell::dds {

using ScanRequestSample = hybridcell_msgs_msg_dds__ScanRequest_;
using DepthScanSample = hybridcell_msgs_msg_dds__DepthScan_;

inline constexpr std::uint32_t kMaxScanAnswer = 80;         // frames x sensors of one answer
inline constexpr std::uint32_t kMaxScanPoints = 2'000'000;  // per cloud (24 MB of xyz)
inline constexpr std::uint16_t kMaxScanFrames = 20;         // per request

// A control point's name as a topic component: 1..32 of [a-z0-9_] (cp1, cp2).
[[nodiscard]] bool valid_control_point_name(const std::string& cp);
// "rt/hybridcell/<cp>/scan_request" and "rt/hybridcell/<cp>/depth_scans".
std::string scan_request_topic_name(const std::string& cp);
std::string depth_scan_topic_name(const std::string& cp);

// What a DepthScan sample borrows besides the points (field table, names, frame id): one per
// writer, reused.
struct DepthScanStorage {
  sensor_msgs_msg_dds__PointField_ fields[3];
  char names[3][2];
  char frame_id[40];
};

// Fills `out` with `n` points (`xyz`, 3 floats each, m; borrowed, must outlive the write), the
// sensor origin `viewpoint`, stamped `stamp_us` (the node's clock), as answer `index` of `count`
// to request `seq`. frame_id is cut to 39 characters. Nothing allocates.
void to_sample(const float* xyz, std::uint32_t n, const Eigen::Vector3d& viewpoint,
               std::uint64_t stamp_us, std::uint32_t seq, std::uint16_t index, std::uint16_t count,
               const char* frame_id, DepthScanStorage* storage, DepthScanSample* out);
// The "cannot scan" answer to request `seq`: count 0 and `error` (borrowed).
void error_sample(std::uint32_t seq, const char* error, DepthScanStorage* storage,
                  DepthScanSample* out);

enum class CloudCheck : std::uint8_t {
  kOk = 0,
  kBadLayout,      // not x, y, z FLOAT32 at offsets 0, 4, 8 with point_step >= 12, or big-endian
  kBadLength,      // data shorter than width x height x point_step, or row_step too small
  kTooManyPoints,  // more than kMaxScanPoints
};
const char* to_string(CloudCheck c);

// The received cloud's finite points (appended to `points`, m) and how many were not finite.
// Untrusted input: the layout and every length are checked before anything is read.
[[nodiscard]] CloudCheck from_sample(const DepthScanSample& s, std::vector<Eigen::Vector3d>* points,
                                     std::size_t* dropped_non_finite);

// Topics, writers and readers of both, under `participant`. Throw DdsError naming the topic.
dds_entity_t create_scan_request_topic(dds_entity_t participant, const std::string& cp);
dds_entity_t create_depth_scan_topic(dds_entity_t participant, const std::string& cp);
dds_entity_t create_scan_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_scan_reader(dds_entity_t participant, dds_entity_t topic);

}  // namespace hybridcell::dds
