// The fused spheres for viewers (docs/distributed.md, topic table): rt/hybridcell/humans/spheres
// (ROS 2 name /hybridcell/humans/spheres), hybridcell_msgs/msg/HumanSpheres.idl, written by
// planner_host with --dds-domain at every publication of the tracker. Not the safety channel:
// safety_mcu hears spheres only over the black-channel UDP protocol; a viewer that misses
// samples costs nothing, so the QoS is best-effort, keep-last 1, volatile, and no deadline.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "hybridcell_msgs/msg/HumanSpheres.h"

namespace hybridcell::dds {

using SpheresSample = hybridcell_msgs_msg_dds__HumanSpheres_;

inline constexpr const char* kSpheresTopicName = "rt/hybridcell/humans/spheres";

// The storage a sample borrows (sequences point into it): one per writer, reused for every
// write; about 2.6 KiB.
struct SpheresStorage {
  hybridcell_msgs_msg_dds__Human_ humans[protocol::kMaxHumans];
  hybridcell_msgs_msg_dds__Sphere_ spheres[protocol::kMaxHumans][protocol::kMaxSpheresPerHuman];
  char frame_id[8];
};

// Fills `out` from `spheres`: header.stamp = its capture time (host clock, µs), frame_id "cell",
// quality 0..1, tracking_uncertainty in m. Counts beyond the protocol's limits are clamped to
// them. Borrows `storage` (must outlive the write); nothing allocates.
void to_sample(const protocol::HumanSpheres& spheres, SpheresStorage* storage, SpheresSample* out);

// The topic and a writer or reader of it under `participant`. Throw DdsError naming the topic.
dds_entity_t create_spheres_topic(dds_entity_t participant);
dds_entity_t create_spheres_writer(dds_entity_t participant, dds_entity_t topic);
dds_entity_t create_spheres_reader(dds_entity_t participant, dds_entity_t topic);

}  // namespace hybridcell::dds
