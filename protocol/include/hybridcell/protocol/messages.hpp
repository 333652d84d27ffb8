// Messages of the host <-> safety_mcu protocol, as plain fixed-capacity structs.
//
// Units: metres, radians, microseconds. Every repeated field has a compile-time capacity and a
// count; entries at index >= count are ignored by the encoder and zeroed by the decoder.
// The wire layout of each struct is in docs/protocol.md.
#pragma once

#include <array>
#include <cstdint>

namespace hybridcell::protocol {

inline constexpr std::size_t kMaxHumans = 4;
inline constexpr std::size_t kMaxSpheresPerHuman = 32;
inline constexpr std::size_t kMaxWaypoints = 64;
inline constexpr std::size_t kMaxJoints = 7;
inline constexpr std::size_t kMaxPayloadCapsules = 2;

enum class MsgType : std::uint8_t {
  kHeartbeat = 1,
  kHumanSpheres = 2,
  kRobotPlan = 3,
  kSafetyStatus = 4,
};

// Liveness in both directions. `echo_seq` is the last sequence number the sender accepted
// from the receiver (0 if none), so each side can see that its frames arrive.
struct Heartbeat {
  std::uint32_t counter = 0;
  std::uint32_t echo_seq = 0;
  std::uint8_t sender_state = 0;  // application-defined, e.g. planner_host's cell state
};

enum class TrackingState : std::uint8_t {
  kTracked = 0,   // all spheres come from fresh measurements
  kOccluded = 1,  // some spheres are predicted; radii include the added uncertainty
  kLost = 2,      // no usable estimate: the safety loop must stop
  kImplausible = 3,  // a measurement jumped faster than a human can move: stop
};
inline constexpr std::uint8_t kTrackingStateCount = 4;

struct Sphere {
  float x = 0, y = 0, z = 0;  // centre in the cell frame, m
  float radius = 0;           // m, already padded by the tracker's position uncertainty
  std::uint8_t quality = 0;   // 0..255 -> 0..1; confidence of the underlying joints
};

struct Human {
  std::uint16_t id = 0;  // stable tracker identity
  TrackingState state = TrackingState::kLost;
  std::uint8_t sphere_count = 0;  // <= kMaxSpheresPerHuman
  std::array<Sphere, kMaxSpheresPerHuman> spheres{};
};

struct HumanSpheres {
  // Capture time of the oldest sensor measurement that went into these spheres, in the common
  // time base (µs). The safety loop ages the data from this, not from the send time.
  std::uint64_t capture_time_us = 0;
  std::uint8_t human_count = 0;  // <= kMaxHumans; 0 means "tracking sees nobody"
  // The tracker's own current bound on its joint position error beyond the sphere padding
  // (calibration, a knocked sensor, a sensor's bias), mm. 0: no estimate; safety_mcu then uses
  // its configured Z_d, and it never uses less than that (the floor). Above
  // kMaxTrackingUncertaintyMm the frame is absurd (ReceiverChecker: out of range).
  std::uint16_t tracking_uncertainty_mm = 0;
  std::array<Human, kMaxHumans> humans{};
};
inline constexpr std::uint16_t kMaxTrackingUncertaintyMm = 500;

struct Waypoint {
  std::uint32_t t_offset_us = 0;  // from RobotPlan::start_time_us, strictly increasing
  std::array<float, kMaxJoints> q{};  // joint positions, rad
};

// A capsule the robot carries (the held part's envelope), in the flange frame: the last joint's
// frame moved to the tool point. Metres.
struct PayloadCapsule {
  std::array<float, 3> a{}, b{};  // segment end points
  float radius = 0;               // > 0
};

struct RobotPlan {
  std::uint32_t plan_id = 0;         // changes whenever the motion changes
  std::uint64_t start_time_us = 0;   // time of waypoint 0 in the common time base
  std::uint8_t joint_count = 0;      // 1..kMaxJoints
  std::uint8_t waypoint_count = 0;   // 0..kMaxWaypoints; 0: no plan (worst-case roll-out)
  std::array<Waypoint, kMaxWaypoints> waypoints{};
  // What the gripper holds during this plan (0: nothing); safety_mcu sweeps it with the tool.
  std::uint8_t payload_count = 0;  // 0..kMaxPayloadCapsules
  std::array<PayloadCapsule, kMaxPayloadCapsules> payload{};
};

enum class SafetyMode : std::uint8_t { kRun = 0, kSlow = 1, kStop = 2, kFault = 3 };
inline constexpr std::uint8_t kSafetyModeCount = 4;

// Bits of SafetyStatus::reasons: every cause currently holding the robot below RUN.
enum SafetyReason : std::uint32_t {
  kReasonNone = 0,
  kReasonSeparation = 1u << 0,          // a human is inside the required separation
  kReasonNoHumanData = 1u << 1,         // no HumanSpheres accepted yet
  kReasonHumanDataStale = 1u << 2,      // HumanSpheres captured longer ago than the watchdog, or
                                        // captured in the future of safety_mcu's clock, or none
                                        // received for the watchdog (monotonic clock)
  kReasonTrackingLost = 1u << 3,        // host reports a lost or implausible track
  kReasonRejectedFrames = 1u << 4,      // repeated rejected frames (latched FAULT)
  kReasonFieldbus = 1u << 5,            // robot link read/write failed or timed out
  kReasonOverrun = 1u << 6,             // consecutive cycle overruns
  kReasonRobotState = 1u << 7,          // robot state absurd or outside limits
  kReasonHoldTime = 1u << 8,            // separation clear, waiting for the hold time
  kReasonResetRequired = 1u << 9,       // FAULT latched, waiting for a reset edge
  kReasonStartup = 1u << 10,            // not yet fully started
  kReasonControllerStopped = 1u << 11,  // the controller braked to drives-off on its own
                                        // (its watchdog, an emergency stop): latched FAULT
  kReasonStartRequired = 1u << 12,      // reset done: waiting for the separate start command
  kReasonHumanImplausible = 1u << 13,   // a tracked person is no plausible body (too few
                                        // spheres, larger than a body, faster than a human)
  kReasonStopIneffective = 1u << 14,    // a commanded stop was not obeyed (no echo, no stop state,
                                        // faster than the braking envelope): latched FAULT, and
                                        // the hardwired stop output opens
  kReasonSpeedMismatch = 1u << 15,      // reported joint speeds disagree with the motion of the
                                        // positions: latched FAULT
  kReasonSpeedNotReduced = 1u << 16,    // speed scaling: the robot is faster than the lowered
                                        // override allows once it must be in force: STOP
};

// Counters are monotonic since safety_mcu start and wrap at 2^32.
struct SafetyStatus {
  SafetyMode mode = SafetyMode::kStop;
  std::uint32_t reasons = kReasonStartup;
  float min_separation_m = 0;       // smallest sphere-to-swept-robot distance this cycle
  float required_separation_m = 0;  // threshold it was compared with
  std::uint8_t speed_override_pct = 0;  // commanded override, 100 in RUN
  std::uint32_t last_spheres_seq = 0;
  std::uint32_t last_plan_seq = 0;
  std::uint32_t fault_flags = 0;  // SafetyReason bits latched into FAULT
  std::uint64_t cycle_count = 0;
  std::uint32_t overrun_count = 0;
  std::uint32_t rejected_count = 0;  // all rejected frames, any reason
  std::uint32_t fieldbus_error_count = 0;
};

}  // namespace hybridcell::protocol
