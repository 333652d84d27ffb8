// The cell's state for viewers (docs/distributed.md, topic table), written by planner_host with
// --dds-domain (planner_host/dds/dds_cell_output.hpp):
//   rt/hybridcell/robot/joint_states  sensor_msgs/msg/JointState.idl      best-effort, keep-last 1
//   rt/hybridcell/safety/status       hybridcell_msgs/msg/SafetyStatus.idl best-effort, keep-last 1
//   rt/hybridcell/cell/instruction    hybridcell_msgs/msg/Instruction.idl  reliable, keep-last 1,
//                                                                           transient-local
//   rt/hybridcell/cell/events         hybridcell_msgs/msg/CellEvent.idl    reliable, keep-last 64
// (ROS 2 names without "rt/"). None of it is a safety channel: the robot obeys safety_mcu, which
// hears nothing on DDS. Joints and status are repeated every turn of the cell loop, so a lost
// sample costs a viewer one frame: best-effort. The instruction changes seldom and a viewer that
// joins late must still see it: reliable and transient-local (the writer keeps the last one).
// Events are a log: reliable, and the last 64 kept for a reader that is briefly slow. The
// reliable writers are keep-last, which Cyclone 0.10 never throttles (only keep-all writers wait
// for acknowledgements), so no write waits for a reader; max_blocking_time is 0 all the same.
#pragma once

#include <cstddef>
#include <cstdint>

#include "hybridcell/dds/participant.hpp"
#include "hybridcell_msgs/msg/CellEvent.h"
#include "hybridcell_msgs/msg/Instruction.h"
#include "hybridcell_msgs/msg/SafetyStatus.h"
#include "sensor_msgs/msg/JointState.h"

namespace hybridcell::dds {

using JointStateSample = sensor_msgs_msg_dds__JointState_;
using SafetyStatusSample = hybridcell_msgs_msg_dds__SafetyStatus_;
using InstructionSample = hybridcell_msgs_msg_dds__Instruction_;
using CellEventSample = hybridcell_msgs_msg_dds__CellEvent_;

inline constexpr const char* kJointStatesTopicName = "rt/hybridcell/robot/joint_states";
inline constexpr const char* kSafetyStatusTopicName = "rt/hybridcell/safety/status";
inline constexpr const char* kInstructionTopicName = "rt/hybridcell/cell/instruction";
inline constexpr const char* kCellEventsTopicName = "rt/hybridcell/cell/events";
inline constexpr std::int32_t kCellEventsDepth = 64;  // events kept by writer and reader
inline constexpr std::size_t kMaxJoints = 8;          // joints a JointState sample carries

enum class CellTopic : std::uint8_t { kJointStates, kSafetyStatus, kInstruction, kCellEvents };

[[nodiscard]] const char* topic_name(CellTopic topic);

// The topic and a writer or reader of it with the QoS above (readers: the same as the writer, so
// they match). Throw DdsError naming the topic.
dds_entity_t create_cell_topic(dds_entity_t participant, CellTopic topic);
dds_entity_t create_cell_writer(dds_entity_t participant, dds_entity_t topic, CellTopic which);
dds_entity_t create_cell_reader(dds_entity_t participant, dds_entity_t topic, CellTopic which);

}  // namespace hybridcell::dds
