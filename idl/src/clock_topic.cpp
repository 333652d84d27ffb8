#include "hybridcell/dds/clock_topic.hpp"

#include <memory>

namespace hybridcell::dds {
namespace {

std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> clock_qos() {
  std::unique_ptr<dds_qos_t, void (*)(dds_qos_t*)> qos(dds_create_qos(), dds_delete_qos);
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, 8);
  dds_qset_durability(qos.get(), DDS_DURABILITY_VOLATILE);
  return qos;
}

dds_entity_t topic(dds_entity_t participant, const dds_topic_descriptor_t* desc,
                   const std::string& name) {
  return check(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr),
               "dds_create_topic(" + name + ")");
}

dds_entity_t reader(dds_entity_t participant, dds_entity_t t, const std::string& name) {
  return check(dds_create_reader(participant, t, clock_qos().get(), nullptr),
               "dds_create_reader(" + name + ")");
}

dds_entity_t writer(dds_entity_t participant, dds_entity_t t, const std::string& name) {
  return check(dds_create_writer(participant, t, clock_qos().get(), nullptr),
               "dds_create_writer(" + name + ")");
}

}  // namespace

std::string clock_reply_topic_name(std::uint16_t sensor_id) {
  return "rt/hybridcell/kinect" + std::to_string(sensor_id) + "/clock_reply";
}

dds_entity_t create_clock_request_reader(dds_entity_t participant) {
  return reader(
      participant,
      topic(participant, &hybridcell_msgs_msg_dds__ClockRequest__desc, kClockRequestTopic),
      kClockRequestTopic);
}

dds_entity_t create_clock_request_writer(dds_entity_t participant) {
  return writer(
      participant,
      topic(participant, &hybridcell_msgs_msg_dds__ClockRequest__desc, kClockRequestTopic),
      kClockRequestTopic);
}

dds_entity_t create_clock_reply_reader(dds_entity_t participant, std::uint16_t sensor_id) {
  const std::string name = clock_reply_topic_name(sensor_id);
  return reader(participant, topic(participant, &hybridcell_msgs_msg_dds__ClockReply__desc, name),
                name);
}

dds_entity_t create_clock_reply_writer(dds_entity_t participant, std::uint16_t sensor_id) {
  const std::string name = clock_reply_topic_name(sensor_id);
  return writer(participant, topic(participant, &hybridcell_msgs_msg_dds__ClockReply__desc, name),
                name);
}

}  // namespace hybridcell::dds
