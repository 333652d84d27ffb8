#include "hybridcell/dds_input/dds_cell_output.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "hybridcell/dds/time_msg.hpp"

namespace hybridcell::dds_input {
namespace {

constexpr std::array<dds::CellTopic, DdsCellOutput::kStreamCount> kTopics = {
    dds::CellTopic::kJointStates, dds::CellTopic::kSafetyStatus, dds::CellTopic::kInstruction,
    dds::CellTopic::kCellEvents};

dds_sequence_double empty_doubles() { return {0, 0, nullptr, false}; }

}  // namespace

DdsCellOutput::DdsCellOutput(std::uint32_t domain_id) : participant_(domain_id) {
  for (std::size_t s = 0; s < kStreamCount; ++s) {
    const dds_entity_t topic = dds::create_cell_topic(participant_.handle(), kTopics[s]);
    writers_[s] = dds::create_cell_writer(participant_.handle(), topic, kTopics[s]);
  }
  for (std::size_t j = 0; j < dds::kMaxJoints; ++j) {
    (void)std::snprintf(joint_names_[j].data(), joint_names_[j].size(), "a%zu", j + 1);
    joint_name_ptrs_[j] = joint_names_[j].data();
  }
}

std::uint64_t DdsCellOutput::written() const {
  std::uint64_t n = 0;
  for (const std::uint64_t w : written_) n += w;
  return n;
}

std::uint64_t DdsCellOutput::failed_writes() const {
  std::uint64_t n = 0;
  for (const std::uint64_t f : failed_) n += f;
  return n;
}

bool DdsCellOutput::write(Stream s, const void* sample) {
  if (dds_write(writers_[s], sample) < 0) {
    ++failed_[s];
    return false;
  }
  ++written_[s];
  return true;
}

bool DdsCellOutput::publish_joints(const std::vector<double>& q_rad, std::uint64_t now_us) {
  const auto n = static_cast<std::uint32_t>(std::min(q_rad.size(), dds::kMaxJoints));
  std::copy_n(q_rad.begin(), n, positions_.begin());
  dds::JointStateSample m{};
  m.header.stamp = dds::to_time_msg(now_us);
  m.header.frame_id = robot_base_.data();
  m.name = {n, n, joint_name_ptrs_.data(), false};
  m.position = {n, n, positions_.data(), false};
  m.velocity = empty_doubles();
  m.effort = empty_doubles();
  return write(kJoints, &m);
}

bool DdsCellOutput::publish_safety(const CellSafety& in) {
  safety_ = in;  // the strings keep their capacity from call to call
  const protocol::SafetyStatus& st = safety_.status;
  dds::SafetyStatusSample m{};
  m.header.stamp = dds::to_time_msg(safety_.received_us);
  m.header.frame_id = no_frame_.data();
  m.mode = safety_.mode_text.data();
  m.reason = safety_.reason.data();
  m.action = safety_.action.data();
  m.fresh = safety_.fresh;
  m.mode_code = static_cast<std::uint8_t>(safety_.mode);
  m.reasons = st.reasons;
  m.fault_flags = st.fault_flags;
  m.min_separation = st.min_separation_m;
  m.required_separation = st.required_separation_m;
  m.speed_fraction = static_cast<float>(std::min<int>(st.speed_override_pct, 100)) / 100.0F;
  m.cycle_count = st.cycle_count;
  m.overrun_count = st.overrun_count;
  m.rejected_count = st.rejected_count;
  m.fieldbus_error_count = st.fieldbus_error_count;
  m.last_spheres_seq = st.last_spheres_seq;
  m.last_plan_seq = st.last_plan_seq;
  return write(kSafety, &m);
}

bool DdsCellOutput::publish_instruction(const CellInstruction& in) {
  instruction_ = in;
  dds::InstructionSample m{};
  m.header.stamp = dds::to_time_msg(instruction_.since_us);
  m.header.frame_id = no_frame_.data();
  m.step = instruction_.step;
  m.step_count = instruction_.step_count;
  m.action = instruction_.action.data();
  m.part = instruction_.part.data();
  m.text = instruction_.text.data();
  m.hint = instruction_.hint.data();
  m.confirm_id = instruction_.confirm_id.data();
  return write(kInstruction, &m);
}

bool DdsCellOutput::publish_event(const std::string& line, std::uint64_t now_us) {
  dds::CellEventSample m{};
  m.header.stamp = dds::to_time_msg(now_us);
  m.header.frame_id = no_frame_.data();
  // dds_write only reads the sample; the C struct has no const member.
  m.line = const_cast<char*>(line.c_str());
  return write(kEvents, &m);
}

}  // namespace hybridcell::dds_input
