// Motion jobs and status on the EKI-style channel (XML over TCP, default port 54600), in the
// style of KUKA Ethernet KRL (the KR C4's side ships in kuka/). One message per line, though a
// receiver also ends one at its root element's closing tag (message_length); the grammar:
//
//   <Job id="7" type="move" part="" n="2"><Point q="0 -1.57 1.57 0 0 0" speed="0.5"/>...</Job>
//   <Job id="8" type="pick" part="MAIN_FAN" n="1"><Point .../></Job>  (move, close gripper)
//   <Job id="9" type="place" part="MAIN_FAN" n="1"><Point .../></Job> (move, open gripper)
//   <Job id="10" type="abort"/>                                   (abort current and queued)
//   <Status job="7" state="running" gripper="open" q="0.1 ..." msg=""/>
//
// encode_job writes part and n on every move/pick/place (part may be empty on a move) and
// neither on an abort. n is the number of Points (optional on input, checked when present):
// EthernetKRL keeps the values of each element path in one FIFO across messages, so the KRL
// program needs it to know which Point values belong to which job (kuka/README.md).
// Units: q in rad, speed a fraction (0, 1] of each joint's maximum speed (then scaled by the
// controller's override). The parser is bounded (kMaxMessageBytes, kMaxWaypoints), never
// throws, and names the problem in `*error` on bad input. Encoding/parsing allocates: these run
// on the host and in kuka_sim, never in the safety loop.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hybridcell/safety/robot_io.hpp"

namespace hybridcell::hw {

inline constexpr std::size_t kMaxMessageBytes = 65536;
inline constexpr std::size_t kMaxWaypoints = 256;
inline constexpr std::uint16_t kDefaultMotionPort = 54600;

using JointArray = std::array<double, safety::kMaxRobotJoints>;

enum class JobType : std::uint8_t { kMove, kPick, kPlace, kAbort };
enum class JobState : std::uint8_t { kQueued, kRunning, kDone, kAborted, kRejected };

struct Waypoint {
  JointArray q{};
  double speed = 0.0;  // fraction of max joint speed, (0, 1]
};

struct MotionJob {
  std::uint32_t id = 0;
  JobType type = JobType::kMove;
  std::string part;              // pick/place only
  std::uint8_t joint_count = 0;  // joints given per waypoint (all waypoints agree)
  std::vector<Waypoint> points;  // empty for abort
};

struct MotionStatus {
  std::uint32_t job_id = 0;
  JobState state = JobState::kQueued;
  bool gripper_closed = false;
  std::uint8_t joint_count = 0;
  JointArray q{};
  std::string message;  // reason for kRejected/kAborted; may be empty
};

const char* to_string(JobType t);
const char* to_string(JobState s);

std::string encode_job(const MotionJob& job);
std::string encode_status(const MotionStatus& status);

// What a message on the channel turned out to be.
enum class MessageKind : std::uint8_t { kJob, kStatus, kFault, kInvalid };

// A fault request to kuka_sim (test seam, never sent to a real controller):
//   <Fault kind="stall|slow|wrong_crc|disconnect|freeze|counter_jump|bus_off|none" ms="100"/>
struct FaultRequest {
  std::string kind;
  std::uint32_t ms = 0;
};

// Length of the first message in a received stream: up to its newline, or up to the end of its
// root element when no newline follows (EthernetKRL's EKI_Send ends a message with its closing
// tag, the host and kuka_sim with a newline). npos while incomplete. A newline right after a
// message is the caller's to skip.
std::size_t message_length(std::string_view buf);

// Parses one message (without its trailing newline). On kInvalid, `*error` says why.
MessageKind parse_message(std::string_view text, MotionJob* job, MotionStatus* status,
                          FaultRequest* fault, std::string* error);

}  // namespace hybridcell::hw
