#include "hybridcell/dds/skeleton_topic.hpp"

#include <cstdio>
#include <memory>

#include "hybridcell/dds/time_msg.hpp"

namespace hybridcell::dds {
namespace {

dds_duration_t to_duration(double s) { return static_cast<dds_duration_t>(s * 1e9); }

// Shared by writer and reader: DDS matches a reader only with writers whose offered QoS is at
// least as strict (deadline no longer, lease no longer), so both sides must use the same values.
std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> skeleton_qos(const SkeletonQos& q,
                                                              std::uint32_t depth) {
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), dds_delete_qos);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, static_cast<std::int32_t>(depth));
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  dds_qset_deadline(qos.get(), to_duration(q.deadline_s));
  dds_qset_liveliness(qos.get(), DDS_LIVELINESS_AUTOMATIC, to_duration(q.liveliness_lease_s));
  return qos;
}

}  // namespace

std::string skeleton_topic_name(std::uint16_t sensor_id) {
  return "rt/hybridcell/kinect" + std::to_string(sensor_id) + "/skeletons";
}

std::uint64_t stamp_us(const SkeletonSample& s) { return from_time_msg(s.header.stamp); }

void to_sample(const hw::SkeletonFrame& frame, std::uint64_t stamp,
               hybridcell_msgs_msg_dds__Body_ (&bodies)[hw::kMaxBodiesPerFrame],
               char (&frame_id)[16], SkeletonSample* out) {
  std::snprintf(frame_id, sizeof frame_id, "kinect%u", static_cast<unsigned>(frame.sensor_id));
  out->header.stamp = to_time_msg(stamp);
  out->header.frame_id = frame_id;
  out->sensor_id = frame.sensor_id;
  out->frame_seq = frame.frame_seq;
  const std::size_t n =
      frame.body_count <= hw::kMaxBodiesPerFrame ? frame.body_count : hw::kMaxBodiesPerFrame;
  for (std::size_t b = 0; b < n; ++b) {
    bodies[b].body_id = frame.bodies[b].body_id;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      const hw::JointSample& js = frame.bodies[b].joints[j];
      bodies[b].position[j] = {js.position_m[0], js.position_m[1], js.position_m[2]};
      bodies[b].state[j] = static_cast<std::uint8_t>(js.state);
    }
  }
  out->bodies._maximum = static_cast<std::uint32_t>(hw::kMaxBodiesPerFrame);
  out->bodies._length = static_cast<std::uint32_t>(n);
  out->bodies._buffer = bodies;
  out->bodies._release = false;
}

const char* to_string(SampleCheck c) {
  switch (c) {
    case SampleCheck::kOk:
      return "ok";
    case SampleCheck::kTooManyBodies:
      return "too many bodies";
    case SampleCheck::kBadState:
      return "joint state out of range";
    case SampleCheck::kInvalidFrame:
      return "frame fails check_frame";
    case SampleCheck::kWrongSensor:
      return "sensor id differs from the topic's";
  }
  return "?";
}

SampleCheck from_sample(const SkeletonSample& s, std::uint16_t expected_sensor,
                        std::uint64_t capture_time_us, hw::SkeletonFrame* out) {
  if (s.sensor_id != expected_sensor) return SampleCheck::kWrongSensor;
  if (s.bodies._length > hw::kMaxBodiesPerFrame) return SampleCheck::kTooManyBodies;
  out->sensor_id = s.sensor_id;
  out->frame_seq = s.frame_seq;
  out->capture_time_us = capture_time_us;
  out->body_count = static_cast<std::uint8_t>(s.bodies._length);
  for (std::size_t b = 0; b < s.bodies._length; ++b) {
    const hybridcell_msgs_msg_dds__Body_& in = s.bodies._buffer[b];
    hw::Body& body = out->bodies[b];
    body.body_id = in.body_id;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      if (in.state[j] > static_cast<std::uint8_t>(hw::JointState::kTracked))
        return SampleCheck::kBadState;
      body.joints[j].position_m = {in.position[j].x, in.position[j].y, in.position[j].z};
      body.joints[j].state = static_cast<hw::JointState>(in.state[j]);
    }
  }
  // The frame crosses into the tracker as JSON, which cannot carry a NaN: refuse it here, by
  // the same rule every other input obeys.
  return hw::check_frame(*out) == hw::FrameCheck::kOk ? SampleCheck::kOk
                                                      : SampleCheck::kInvalidFrame;
}

dds_entity_t create_skeleton_topic(dds_entity_t participant, std::uint16_t sensor_id) {
  const std::string name = skeleton_topic_name(sensor_id);
  return check(dds_create_topic(participant, &hybridcell_msgs_msg_dds__SkeletonFrame__desc,
                                name.c_str(), nullptr, nullptr),
               "dds_create_topic(" + name + ")");
}

dds_entity_t create_skeleton_writer(dds_entity_t participant, dds_entity_t topic,
                                    const SkeletonQos& qos) {
  const auto q = skeleton_qos(qos, 1);
  return check(dds_create_writer(participant, topic, q.get(), nullptr),
               "dds_create_writer(skeletons)");
}

dds_entity_t create_skeleton_reader(dds_entity_t participant, dds_entity_t topic,
                                    const SkeletonQos& qos) {
  const auto q = skeleton_qos(qos, qos.depth);
  return check(dds_create_reader(participant, topic, q.get(), nullptr),
               "dds_create_reader(skeletons)");
}

}  // namespace hybridcell::dds
