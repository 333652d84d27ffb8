// Sample messages at empty, typical and full capacity for the protocol suites.
#pragma once

#include <cstdint>

#include "hybridcell/protocol/frame.hpp"

namespace hybridcell::protocol::test {

inline HumanSpheres spheres(int humans, int per_human) {
  HumanSpheres m;
  m.capture_time_us = 123'456'789;
  m.human_count = static_cast<std::uint8_t>(humans);
  m.tracking_uncertainty_mm = 42;  // a tracker that reports its own error (docs/protocol.md)
  for (int h = 0; h < humans; ++h) {
    Human& hu = m.humans[static_cast<std::size_t>(h)];
    hu.id = static_cast<std::uint16_t>(7 + h);
    hu.state = h % 2 ? TrackingState::kOccluded : TrackingState::kTracked;
    hu.sphere_count = static_cast<std::uint8_t>(per_human);
    for (int s = 0; s < per_human; ++s) {
      Sphere& sp = hu.spheres[static_cast<std::size_t>(s)];
      sp.x = 0.01F * static_cast<float>(s) - 1.5F;
      sp.y = 0.5F + 0.001F * static_cast<float>(h * 40 + s);
      sp.z = 1.1F;
      sp.radius = 0.06F + 0.001F * static_cast<float>(s);
      sp.quality = static_cast<std::uint8_t>(s * 7);
    }
  }
  return m;
}

inline RobotPlan plan(int joints, int waypoints) {
  RobotPlan p;
  p.plan_id = 42;
  p.start_time_us = 987'654'321;
  p.joint_count = static_cast<std::uint8_t>(joints);
  p.waypoint_count = static_cast<std::uint8_t>(waypoints);
  for (int i = 0; i < waypoints; ++i) {
    Waypoint& w = p.waypoints[static_cast<std::size_t>(i)];
    w.t_offset_us = static_cast<std::uint32_t>(i * 12'000);
    for (int j = 0; j < joints; ++j) w.q[static_cast<std::size_t>(j)] = 0.1F * static_cast<float>(i - j);
  }
  return p;
}

inline SafetyStatus status() {
  SafetyStatus s;
  s.mode = SafetyMode::kSlow;
  s.reasons = kReasonSeparation | kReasonHoldTime;
  s.min_separation_m = 0.73F;
  s.required_separation_m = 0.91F;
  s.speed_override_pct = 30;
  s.last_spheres_seq = 1001;
  s.last_plan_seq = 77;
  s.fault_flags = kReasonFieldbus;
  s.cycle_count = 0x1'0000'0001ull;
  s.overrun_count = 3;
  s.rejected_count = 9;
  s.fieldbus_error_count = 2;
  return s;
}

inline Key test_key() {
  Key k;
  k.present = true;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(0xA0 + i);
  return k;
}

inline FrameHeader header(std::uint32_t seq, std::uint64_t ts_us) {
  FrameHeader h;
  h.source_id = 1;
  h.destination_id = 2;
  h.connection_id = 0x0123456789ABCDEFull;
  h.sequence = seq;
  h.timestamp_us = ts_us;
  return h;
}

}  // namespace hybridcell::protocol::test
