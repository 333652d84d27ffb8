// The clock exchange topics (hybridcell_msgs/msg/ClockExchange.idl, docs/distributed.md
// "Clocks"): the host's requests on rt/hybridcell/clock/request, each node's replies on
// rt/hybridcell/kinect<ID>/clock_reply. Best-effort, keep-last 8, volatile: a lost exchange is
// simply not counted, the next one comes a period later.
#pragma once

#include <cstdint>
#include <string>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell_msgs/msg/ClockExchange.h"

namespace hybridcell::dds {

using ClockRequest = hybridcell_msgs_msg_dds__ClockRequest_;
using ClockReply = hybridcell_msgs_msg_dds__ClockReply_;

inline constexpr const char* kClockRequestTopic = "rt/hybridcell/clock/request";
// "rt/hybridcell/kinect<ID>/clock_reply".
std::string clock_reply_topic_name(std::uint16_t sensor_id);

// Topic plus reader or writer under `participant`; throw DdsError naming the topic.
dds_entity_t create_clock_request_reader(dds_entity_t participant);
dds_entity_t create_clock_request_writer(dds_entity_t participant);
dds_entity_t create_clock_reply_reader(dds_entity_t participant, std::uint16_t sensor_id);
dds_entity_t create_clock_reply_writer(dds_entity_t participant, std::uint16_t sensor_id);

}  // namespace hybridcell::dds
