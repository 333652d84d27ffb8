// The cell's state on DDS for viewers (issue 25, docs/distributed.md): planner_host with
// --dds-domain N writes the robot's joints, safety_mcu's status, the worker's current instruction
// and every event-log line (cell_topics.hpp has the topics and their QoS), so RViz2 or Foxglove
// on a ROS 2 system with Cyclone DDS follow the cell as its display does. DDS is not safety-rated
// and none of this is a safety function: the robot obeys safety_mcu, which hears nothing here. A
// failed write is counted (failed_writes()), never thrown and never acted on.
//
// Owns its participant (Cyclone shares a domain's threads and sockets among a process's
// participants, so this costs one more participant in discovery, not a second stack). No write
// blocks the cell: joints and status are best-effort (they wait for no reader); the instruction
// and the events are reliable keep-last, which Cyclone does not throttle on slow readers, and
// max_blocking_time 0. Each publish_* is for one thread at a time (the main loop's); different
// ones may run on different threads (separate samples and counters). Cost per call: the copy of
// a few strings into storage owned here (no allocation once they have grown to size) and one
// dds_write (serialisation, a UDP send per matched locator). The constructor throws
// dds::DdsError naming the entity that could not be created.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "hybridcell/dds/cell_topics.hpp"
#include "hybridcell/dds/participant.hpp"
#include "hybridcell/protocol/messages.hpp"

namespace hybridcell::dds_input {

// safety_mcu's status as the display shows it.
struct CellSafety {
  protocol::SafetyStatus status;  // the last one received (defaults if none)
  std::uint64_t received_us = 0;  // host clock, µs; 0 = never
  bool fresh = false;             // received within the display's 0.5 s
  // The displayed mode (STOP while stale) and the display's words for it.
  protocol::SafetyMode mode = protocol::SafetyMode::kStop;
  std::string mode_text, reason, action;
};

// The worker's current step as the display shows it (display::InstructionView and StepAction).
struct CellInstruction {
  int step = 0, step_count = 0;  // 1-based; 0 = none yet
  std::string action, part, text, hint, confirm_id;
  std::uint64_t since_us = 0;  // host clock, µs: when it became current
};

class DdsCellOutput {
 public:
  enum Stream : std::uint8_t { kJoints, kSafety, kInstruction, kEvents, kStreamCount };

  explicit DdsCellOutput(std::uint32_t domain_id);
  DdsCellOutput(const DdsCellOutput&) = delete;
  DdsCellOutput& operator=(const DdsCellOutput&) = delete;

  // Joints a1..aN, positions in rad (the first dds::kMaxJoints of q_rad), velocity and effort
  // empty, stamped now_us (host clock, µs), frame_id "robot_base" (as the MCAP recording).
  bool publish_joints(const std::vector<double>& q_rad, std::uint64_t now_us);
  // Stamped with the status's received_us. Speed as a fraction 0..1 of the override.
  bool publish_safety(const CellSafety& safety);
  // The writer keeps it for a viewer that joins later (transient-local).
  bool publish_instruction(const CellInstruction& instruction);
  // One event-log line (JSON, as written), stamped now_us; borrowed for the call only.
  bool publish_event(const std::string& line, std::uint64_t now_us);

  // All return false when Cyclone refused the write (counted in failed_writes()).
  [[nodiscard]] std::uint64_t written(Stream s) const { return written_[s]; }
  [[nodiscard]] std::uint64_t failed_writes(Stream s) const { return failed_[s]; }
  [[nodiscard]] std::uint64_t written() const;        // all streams
  [[nodiscard]] std::uint64_t failed_writes() const;  // all streams
  // The writer of a stream, for its QoS and status (tests, diagnostics).
  [[nodiscard]] dds_entity_t writer(Stream s) const { return writers_[s]; }

 private:
  bool write(Stream s, const void* sample);

  dds::Participant participant_;
  std::array<dds_entity_t, kStreamCount> writers_{};
  std::array<std::uint64_t, kStreamCount> written_{};
  std::array<std::uint64_t, kStreamCount> failed_{};
  // Storage the samples borrow.
  std::array<std::array<char, 4>, dds::kMaxJoints> joint_names_{};
  std::array<char*, dds::kMaxJoints> joint_name_ptrs_{};
  std::array<double, dds::kMaxJoints> positions_{};
  std::array<char, 11> robot_base_{"robot_base"};
  std::array<char, 1> no_frame_{""};
  CellSafety safety_;
  CellInstruction instruction_;
};

}  // namespace hybridcell::dds_input
