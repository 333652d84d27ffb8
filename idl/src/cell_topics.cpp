#include "hybridcell/dds/cell_topics.hpp"

#include <memory>
#include <string>

namespace hybridcell::dds {
namespace {

using QosPtr = std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)>;

const dds_topic_descriptor_t* descriptor(CellTopic topic) {
  switch (topic) {
    case CellTopic::kJointStates:
      return &sensor_msgs_msg_dds__JointState__desc;
    case CellTopic::kSafetyStatus:
      return &hybridcell_msgs_msg_dds__SafetyStatus__desc;
    case CellTopic::kInstruction:
      return &hybridcell_msgs_msg_dds__Instruction__desc;
    case CellTopic::kCellEvents:
      break;
  }
  return &hybridcell_msgs_msg_dds__CellEvent__desc;
}

QosPtr cell_qos(CellTopic topic) {
  QosPtr qos(dds_create_qos(), dds_delete_qos);
  switch (topic) {
    case CellTopic::kJointStates:
    case CellTopic::kSafetyStatus:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      break;
    case CellTopic::kInstruction:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, 0);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(qos.get(), DDS_DURABILITY_TRANSIENT_LOCAL);
      break;
    case CellTopic::kCellEvents:
      dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, 0);
      dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, kCellEventsDepth);
      dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
      break;
  }
  return qos;
}

}  // namespace

const char* topic_name(CellTopic topic) {
  switch (topic) {
    case CellTopic::kJointStates:
      return kJointStatesTopicName;
    case CellTopic::kSafetyStatus:
      return kSafetyStatusTopicName;
    case CellTopic::kInstruction:
      return kInstructionTopicName;
    case CellTopic::kCellEvents:
      break;
  }
  return kCellEventsTopicName;
}

dds_entity_t create_cell_topic(dds_entity_t participant, CellTopic topic) {
  return check(
      dds_create_topic(participant, descriptor(topic), topic_name(topic), nullptr, nullptr),
      std::string("dds_create_topic(") + topic_name(topic) + ")");
}

dds_entity_t create_cell_writer(dds_entity_t participant, dds_entity_t topic, CellTopic which) {
  const QosPtr q = cell_qos(which);
  return check(dds_create_writer(participant, topic, q.get(), nullptr),
               std::string("dds_create_writer(") + topic_name(which) + ")");
}

dds_entity_t create_cell_reader(dds_entity_t participant, dds_entity_t topic, CellTopic which) {
  const QosPtr q = cell_qos(which);
  return check(dds_create_reader(participant, topic, q.get(), nullptr),
               std::string("dds_create_reader(") + topic_name(which) + ")");
}

}  // namespace hybridcell::dds
