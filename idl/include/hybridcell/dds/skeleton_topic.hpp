// The skeleton topic of the perception side (docs/distributed.md, topic table): its ROS 2 name,
// its QoS, and the conversion between hw::SkeletonFrame and the IDL sample
// (hybridcell_msgs/msg/SkeletonFrame.idl).
//
// One topic per sensor, rt/hybridcell/kinect<ID>/skeletons (ROS 2 name /hybridcell/kinect<ID>/
// skeletons), so deadline and liveliness are per sensor node: a node that dies or freezes is
// seen by the host's reader of that topic alone.
// QoS: best-effort, keep-last (a late skeleton is worth less than the next one; no resends),
// volatile, automatic liveliness with a lease, and a deadline the writer promises to meet.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell/hw/skeleton.hpp"
#include "hybridcell_msgs/msg/SkeletonFrame.h"

namespace hybridcell::dds {

using SkeletonSample = hybridcell_msgs_msg_dds__SkeletonFrame_;

struct SkeletonQos {
  double deadline_s = 0.1;          // 3 frames at 30 Hz: a frame every this long or "missed"
  double liveliness_lease_s = 0.5;  // automatic: the node's process asserts it while it runs
  std::uint32_t depth = 4;          // keep-last history (reader; the writer keeps 1)
};

// "rt/hybridcell/kinect<ID>/skeletons".
std::string skeleton_topic_name(std::uint16_t sensor_id);

// The sample's stamp (header.stamp) as µs of the sender's clock, and back. Stamps are
// CLOCK_MONOTONIC-like (µs since an arbitrary epoch), carried in builtin_interfaces/Time.
std::uint64_t stamp_us(const SkeletonSample& s);

// Fills `out` from `frame`, stamped `stamp_us` (the sender's clock). `out` borrows storage:
// bodies point into `bodies` and frame_id into `frame_id` (both must outlive the write);
// nothing allocates. `frame.body_count` must be <= hw::kMaxBodiesPerFrame (check_frame).
void to_sample(const hw::SkeletonFrame& frame, std::uint64_t stamp_us,
               hybridcell_msgs_msg_dds__Body_ (&bodies)[hw::kMaxBodiesPerFrame],
               char (&frame_id)[16], SkeletonSample* out);

enum class SampleCheck : std::uint8_t {
  kOk = 0,
  kTooManyBodies,  // more than hw::kMaxBodiesPerFrame (a foreign writer ignoring the bound)
  kBadState,       // a joint state outside 0..2
  kWrongSensor,    // sensor_id is not the topic's sensor
  kInvalidFrame,   // the copied frame fails hw::check_frame (non-finite or absurd position, ...)
};
const char* to_string(SampleCheck c);

// The received sample as a frame whose capture time is `capture_time_us` (the host's clock,
// after the clock correction). Untrusted input: checks what it copies; on an error `*out` is
// unspecified. No allocation.
[[nodiscard]] SampleCheck from_sample(const SkeletonSample& s, std::uint16_t expected_sensor,
                                      std::uint64_t capture_time_us, hw::SkeletonFrame* out);

// The topic, and a reader or writer of it with SkeletonQos, under `participant`.
// Throw DdsError naming the topic.
dds_entity_t create_skeleton_topic(dds_entity_t participant, std::uint16_t sensor_id);
dds_entity_t create_skeleton_writer(dds_entity_t participant, dds_entity_t topic,
                                    const SkeletonQos& qos);
dds_entity_t create_skeleton_reader(dds_entity_t participant, dds_entity_t topic,
                                    const SkeletonQos& qos);

}  // namespace hybridcell::dds
