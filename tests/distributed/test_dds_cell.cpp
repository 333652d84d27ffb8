// The cell's state on DDS for viewers (dds_cell_output.hpp): what planner_host writes on the
// joint-state, safety-status, instruction and event topics is what a subscriber of the ROS 2-named
// topics reads, field by field, with real Cyclone readers on a domain of this process's own
// (1 + pid % 100); a late viewer still gets the current instruction (transient-local).
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "hybridcell/dds/cell_topics.hpp"
#include "hybridcell/dds_input/dds_cell_output.hpp"

// Last: CppUTest's leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using dds::CellTopic;
using dds_input::DdsCellOutput;

namespace {

std::uint32_t own_domain() { return static_cast<std::uint32_t>(1 + getpid() % 100); }

// A viewer: its own participant with one reader of `topic`.
struct Viewer {
  explicit Viewer(CellTopic topic)
      : participant(own_domain()),
        reader(dds::create_cell_reader(
            participant.handle(), dds::create_cell_topic(participant.handle(), topic), topic)) {}
  dds::Participant participant;
  dds_entity_t reader;
};

// Calls `write` every 20 ms until `reader` has a sample (best-effort: samples written before
// discovery matched the reader are gone), for at most 5 s; then hands the sample to `check` and
// returns the loan. False if none came.
bool read_one(dds_entity_t reader, const std::function<void()>& write,
              const std::function<void(const void*)>& check) {
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  dds_return_t n = 0;
  for (int i = 0; i < 250 && n <= 0; ++i) {
    write();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    n = dds_take(reader, samples, info, 1, 1);
  }
  if (n != 1 || !info[0].valid_data) return false;
  check(samples[0]);
  return dds_return_loan(reader, samples, n) == DDS_RETCODE_OK;
}

// Waits, for at most 5 s, until `writer` and `reader` have matched each other.
bool matched(dds_entity_t writer, dds_entity_t reader) {
  for (int i = 0; i < 250; ++i) {
    dds_publication_matched_status_t pub{};
    dds_subscription_matched_status_t sub{};
    if (dds_get_publication_matched_status(writer, &pub) == DDS_RETCODE_OK &&
        dds_get_subscription_matched_status(reader, &sub) == DDS_RETCODE_OK &&
        pub.current_count >= 1 && sub.current_count >= 1)
      return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

std::string name_of(dds_entity_t topic) {
  char buf[128] = {};
  return dds_get_name(topic, buf, sizeof buf) >= 0 ? buf : "";
}

std::string type_of(dds_entity_t topic) {
  char buf[128] = {};
  return dds_get_type_name(topic, buf, sizeof buf) >= 0 ? buf : "";
}

// The writer's reliability kind (-1 if unreadable) and, into *max_blocking, its max_blocking_time.
dds_reliability_kind_t reliability_of(dds_entity_t writer, dds_duration_t* max_blocking = nullptr) {
  dds_qos_t* qos = dds_create_qos();
  dds_reliability_kind_t kind = DDS_RELIABILITY_BEST_EFFORT;
  dds_duration_t blocking = -1;
  if (dds_get_qos(writer, qos) != DDS_RETCODE_OK || !dds_qget_reliability(qos, &kind, &blocking))
    kind = static_cast<dds_reliability_kind_t>(-1);
  if (max_blocking != nullptr) *max_blocking = blocking;
  dds_delete_qos(qos);
  return kind;
}

dds_input::CellInstruction step(int n, const std::string& part) {
  dds_input::CellInstruction in;
  in.step = n;
  in.step_count = 12;
  in.action = "place_fixture";
  in.part = part;
  in.text = "Place " + part + " on ASSEMBLY TABLE";
  in.hint = "Not SECOND COMPRESSOR: look for 14 blades";
  in.confirm_id = "fixture-" + std::to_string(n);
  in.since_us = 7'000'250'000ULL + static_cast<std::uint64_t>(n);
  return in;
}

}  // namespace

TEST_GROUP(DdsCell){};

TEST(DdsCell, TheTopicsAndTypesCarryTheRos2Names) {
  dds::Participant p(own_domain());
  const dds_entity_t joints = dds::create_cell_topic(p.handle(), CellTopic::kJointStates);
  const dds_entity_t safety = dds::create_cell_topic(p.handle(), CellTopic::kSafetyStatus);
  const dds_entity_t instruction = dds::create_cell_topic(p.handle(), CellTopic::kInstruction);
  const dds_entity_t events = dds::create_cell_topic(p.handle(), CellTopic::kCellEvents);
  STRCMP_EQUAL("rt/hybridcell/robot/joint_states", name_of(joints).c_str());
  STRCMP_EQUAL("sensor_msgs::msg::dds_::JointState_", type_of(joints).c_str());
  STRCMP_EQUAL("rt/hybridcell/safety/status", name_of(safety).c_str());
  STRCMP_EQUAL("hybridcell_msgs::msg::dds_::SafetyStatus_", type_of(safety).c_str());
  STRCMP_EQUAL("rt/hybridcell/cell/instruction", name_of(instruction).c_str());
  STRCMP_EQUAL("hybridcell_msgs::msg::dds_::Instruction_", type_of(instruction).c_str());
  STRCMP_EQUAL("rt/hybridcell/cell/events", name_of(events).c_str());
  STRCMP_EQUAL("hybridcell_msgs::msg::dds_::CellEvent_", type_of(events).c_str());
}

TEST(DdsCell, TheInstructionAndEventWritersAreReliableWithoutBlockingTheJointsAndStatusBestEffort) {
  DdsCellOutput out(own_domain());
  LONGS_EQUAL(DDS_RELIABILITY_BEST_EFFORT, reliability_of(out.writer(DdsCellOutput::kJoints)));
  LONGS_EQUAL(DDS_RELIABILITY_BEST_EFFORT, reliability_of(out.writer(DdsCellOutput::kSafety)));
  dds_duration_t blocking = -1;
  LONGS_EQUAL(DDS_RELIABILITY_RELIABLE,
              reliability_of(out.writer(DdsCellOutput::kInstruction), &blocking));
  LONGS_EQUAL(0, blocking);
  blocking = -1;
  LONGS_EQUAL(DDS_RELIABILITY_RELIABLE,
              reliability_of(out.writer(DdsCellOutput::kEvents), &blocking));
  LONGS_EQUAL(0, blocking);
  dds_qos_t* qos = dds_create_qos();
  dds_history_kind_t history = DDS_HISTORY_KEEP_ALL;
  std::int32_t depth = 0;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  LONGS_EQUAL(DDS_RETCODE_OK, dds_get_qos(out.writer(DdsCellOutput::kEvents), qos));
  CHECK(dds_qget_history(qos, &history, &depth));
  LONGS_EQUAL(DDS_HISTORY_KEEP_LAST, history);
  LONGS_EQUAL(64, depth);
  LONGS_EQUAL(DDS_RETCODE_OK, dds_get_qos(out.writer(DdsCellOutput::kInstruction), qos));
  CHECK(dds_qget_durability(qos, &durability));
  LONGS_EQUAL(DDS_DURABILITY_TRANSIENT_LOCAL, durability);
  dds_delete_qos(qos);
}

TEST(DdsCell, AViewerReadsTheJointsA1ToA6InRadiansWithEmptyVelocityAndEffort) {
  DdsCellOutput out(own_domain());
  const Viewer viewer(CellTopic::kJointStates);
  const std::vector<double> q = {0.1, -1.2, 2.3, -0.4, 1.5, -3.1};
  bool ok = true;
  CHECK(read_one(
      viewer.reader, [&] { ok = out.publish_joints(q, 3'000'000'500ULL) && ok; },
      [&](const void* s) {
        const auto& got = *static_cast<const dds::JointStateSample*>(s);
        LONGS_EQUAL(3000, got.header.stamp.sec);
        LONGS_EQUAL(500'000, got.header.stamp.nanosec);
        STRCMP_EQUAL("robot_base", got.header.frame_id);
        LONGS_EQUAL(6, got.name._length);
        LONGS_EQUAL(6, got.position._length);
        for (std::size_t j = 0; j < 6; ++j) {
          STRCMP_EQUAL(("a" + std::to_string(j + 1)).c_str(), got.name._buffer[j]);
          DOUBLES_EQUAL(q[j], got.position._buffer[j], 0.0);
        }
        LONGS_EQUAL(0, got.velocity._length);
        LONGS_EQUAL(0, got.effort._length);
      }));
  CHECK(ok);
  LONGS_EQUAL(0, out.failed_writes());
}

TEST(DdsCell, AViewerReadsTheSafetyStatusInTheDisplaysWordsWithEveryNumber) {
  DdsCellOutput out(own_domain());
  const Viewer viewer(CellTopic::kSafetyStatus);
  dds_input::CellSafety s;
  s.status.mode = protocol::SafetyMode::kSlow;
  s.status.reasons = protocol::kReasonSeparation;
  s.status.min_separation_m = 0.83F;
  s.status.required_separation_m = 0.62F;
  s.status.speed_override_pct = 40;
  s.status.last_spheres_seq = 1234;
  s.status.last_plan_seq = 56;
  s.status.fault_flags = protocol::kReasonFieldbus;
  s.status.cycle_count = 5'000'000'000ULL;
  s.status.overrun_count = 3;
  s.status.rejected_count = 4;
  s.status.fieldbus_error_count = 5;
  s.fresh = true;
  s.mode = protocol::SafetyMode::kSlow;
  s.mode_text = "SLOW";
  s.reason = "a person is near the robot";
  s.action = "";
  s.received_us = 9'000'000'123ULL;
  CHECK(read_one(
      viewer.reader, [&] { (void)out.publish_safety(s); },
      [&](const void* p) {
        const auto& got = *static_cast<const dds::SafetyStatusSample*>(p);
        LONGS_EQUAL(9000, got.header.stamp.sec);
        LONGS_EQUAL(123'000, got.header.stamp.nanosec);
        STRCMP_EQUAL("", got.header.frame_id);
        STRCMP_EQUAL("SLOW", got.mode);
        STRCMP_EQUAL("a person is near the robot", got.reason);
        STRCMP_EQUAL("", got.action);
        CHECK(got.fresh);
        LONGS_EQUAL(1, got.mode_code);
        LONGS_EQUAL(protocol::kReasonSeparation, got.reasons);
        LONGS_EQUAL(protocol::kReasonFieldbus, got.fault_flags);
        DOUBLES_EQUAL(0.83, got.min_separation, 1e-6);
        DOUBLES_EQUAL(0.62, got.required_separation, 1e-6);
        DOUBLES_EQUAL(0.40, got.speed_fraction, 1e-6);
        CHECK(got.cycle_count == 5'000'000'000ULL);
        LONGS_EQUAL(3, got.overrun_count);
        LONGS_EQUAL(4, got.rejected_count);
        LONGS_EQUAL(5, got.fieldbus_error_count);
        LONGS_EQUAL(1234, got.last_spheres_seq);
        LONGS_EQUAL(56, got.last_plan_seq);
      }));
  LONGS_EQUAL(0, out.failed_writes());
  CHECK(out.written(DdsCellOutput::kSafety) >= 1);
}

TEST(DdsCell, AViewerThatJoinsAfterTheWriteStillGetsTheCurrentInstruction) {
  DdsCellOutput out(own_domain());
  CHECK(out.publish_instruction(step(3, "FRONT SHAFT")));
  CHECK(out.publish_instruction(step(4, "MAIN FAN")));  // the current one: keep-last 1
  const Viewer viewer(CellTopic::kInstruction);         // joins now, written to nobody before
  void* samples[2] = {nullptr, nullptr};
  dds_sample_info_t info[2];
  dds_return_t n = 0;
  for (int i = 0; i < 250 && n <= 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    n = dds_take(viewer.reader, samples, info, 2, 2);
  }
  LONGS_EQUAL(1, n);
  CHECK(info[0].valid_data);
  const auto& got = *static_cast<const dds::InstructionSample*>(samples[0]);
  LONGS_EQUAL(7000, got.header.stamp.sec);
  LONGS_EQUAL(250'004'000, got.header.stamp.nanosec);
  LONGS_EQUAL(4, got.step);
  LONGS_EQUAL(12, got.step_count);
  STRCMP_EQUAL("place_fixture", got.action);
  STRCMP_EQUAL("MAIN FAN", got.part);
  STRCMP_EQUAL("Place MAIN FAN on ASSEMBLY TABLE", got.text);
  STRCMP_EQUAL("Not SECOND COMPRESSOR: look for 14 blades", got.hint);
  STRCMP_EQUAL("fixture-4", got.confirm_id);
  CHECK(dds_return_loan(viewer.reader, samples, n) == DDS_RETCODE_OK);
  LONGS_EQUAL(0, out.failed_writes());
}

TEST(DdsCell, AViewerReadsEveryEventLineInTheOrderWritten) {
  DdsCellOutput out(own_domain());
  const Viewer viewer(CellTopic::kCellEvents);
  CHECK(matched(out.writer(DdsCellOutput::kEvents), viewer.reader));
  std::vector<std::string> lines;
  for (int i = 0; i < 40; ++i) {
    lines.push_back(R"({"type":"decision","t":)" + std::to_string(10 + i) +
                    R"(.5,"kind":"accept","part":"MAIN FAN","text":"MAIN FAN as planned"})");
    CHECK(out.publish_event(lines.back(), 1'000'000ULL * static_cast<std::uint64_t>(10 + i)));
  }
  std::vector<std::string> got;
  std::vector<std::int32_t> secs;
  void* samples[64] = {nullptr};
  dds_sample_info_t info[64];
  for (int i = 0; i < 250 && got.size() < lines.size(); ++i) {
    const dds_return_t n = dds_take(viewer.reader, samples, info, 64, 64);
    for (dds_return_t k = 0; k < n; ++k) {
      if (!info[k].valid_data) continue;
      const auto& e = *static_cast<const dds::CellEventSample*>(samples[k]);
      got.emplace_back(e.line);
      secs.push_back(e.header.stamp.sec);
    }
    if (n > 0) CHECK(dds_return_loan(viewer.reader, samples, n) == DDS_RETCODE_OK);
    if (got.size() < lines.size()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  LONGS_EQUAL(lines.size(), got.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    STRCMP_EQUAL(lines[i].c_str(), got[i].c_str());
    LONGS_EQUAL(10 + static_cast<long>(i), secs[i]);
  }
  LONGS_EQUAL(0, out.failed_writes());
  LONGS_EQUAL(40, out.written(DdsCellOutput::kEvents));
}
