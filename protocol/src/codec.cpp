#include "codec.hpp"

#include <variant>

namespace hybridcell::protocol::detail {
namespace {

void put(const Heartbeat& m, Writer& w) {
  w.u32(m.counter);
  w.u32(m.echo_seq);
  w.u8(m.sender_state);
  w.zeros(3);
}

bool put(const HumanSpheres& m, Writer& w) {
  if (m.human_count > kMaxHumans) return false;
  w.u64(m.capture_time_us);
  w.u8(m.human_count);
  w.u16(m.tracking_uncertainty_mm);
  w.zeros(1);
  for (std::size_t h = 0; h < m.human_count; ++h) {
    const Human& hu = m.humans[h];
    if (hu.sphere_count > kMaxSpheresPerHuman) return false;
    w.u16(hu.id);
    w.u8(static_cast<std::uint8_t>(hu.state));
    w.u8(hu.sphere_count);
    for (std::size_t s = 0; s < hu.sphere_count; ++s) {
      const Sphere& sp = hu.spheres[s];
      w.f32(sp.x);
      w.f32(sp.y);
      w.f32(sp.z);
      w.f32(sp.radius);
      w.u8(sp.quality);
    }
  }
  return true;
}

bool put(const RobotPlan& m, Writer& w) {
  if (m.joint_count > kMaxJoints || m.waypoint_count > kMaxWaypoints ||
      m.payload_count > kMaxPayloadCapsules) {
    return false;
  }
  w.u32(m.plan_id);
  w.u64(m.start_time_us);
  w.u8(m.joint_count);
  w.u8(m.waypoint_count);
  w.u8(m.payload_count);
  w.zeros(1);
  for (std::size_t i = 0; i < m.waypoint_count; ++i) {
    w.u32(m.waypoints[i].t_offset_us);
    for (std::size_t j = 0; j < m.joint_count; ++j) w.f32(m.waypoints[i].q[j]);
  }
  for (std::size_t c = 0; c < m.payload_count; ++c) {
    for (const float v : m.payload[c].a) w.f32(v);
    for (const float v : m.payload[c].b) w.f32(v);
    w.f32(m.payload[c].radius);
  }
  return true;
}

void put(const SafetyStatus& m, Writer& w) {
  w.u8(static_cast<std::uint8_t>(m.mode));
  w.u8(m.speed_override_pct);
  w.zeros(2);
  w.u32(m.reasons);
  w.f32(m.min_separation_m);
  w.f32(m.required_separation_m);
  w.u32(m.last_spheres_seq);
  w.u32(m.last_plan_seq);
  w.u32(m.fault_flags);
  w.u64(m.cycle_count);
  w.u32(m.overrun_count);
  w.u32(m.rejected_count);
  w.u32(m.fieldbus_error_count);
}

bool get(Reader& r, Heartbeat* m) {
  m->counter = r.u32();
  m->echo_seq = r.u32();
  m->sender_state = r.u8();
  r.reserved(3);
  return true;
}

bool get(Reader& r, HumanSpheres* m) {
  m->capture_time_us = r.u64();
  m->human_count = r.u8();
  m->tracking_uncertainty_mm = r.u16();
  r.reserved(1);
  if (m->human_count > kMaxHumans) return false;
  for (std::size_t h = 0; h < m->human_count; ++h) {
    Human& hu = m->humans[h];
    hu.id = r.u16();
    // The enum is range-checked by ReceiverChecker; keeping the raw value lets it say so.
    hu.state = static_cast<TrackingState>(r.u8());
    hu.sphere_count = r.u8();
    if (hu.sphere_count > kMaxSpheresPerHuman) return false;
    // A count larger than what the datagram holds is caught here, before the loop reads.
    if (r.remaining() < hu.sphere_count * kSphereSize) return false;
    for (std::size_t s = 0; s < hu.sphere_count; ++s) {
      Sphere& sp = hu.spheres[s];
      sp.x = r.f32();
      sp.y = r.f32();
      sp.z = r.f32();
      sp.radius = r.f32();
      sp.quality = r.u8();
    }
  }
  return true;
}

bool get(Reader& r, RobotPlan* m) {
  m->plan_id = r.u32();
  m->start_time_us = r.u64();
  m->joint_count = r.u8();
  m->waypoint_count = r.u8();
  m->payload_count = r.u8();
  r.reserved(1);
  if (m->joint_count > kMaxJoints || m->waypoint_count > kMaxWaypoints ||
      m->payload_count > kMaxPayloadCapsules) {
    return false;
  }
  if (r.remaining() != m->waypoint_count * (4 + 4 * std::size_t{m->joint_count}) +
                           m->payload_count * kPayloadCapsuleSize) {
    return false;
  }
  for (std::size_t i = 0; i < m->waypoint_count; ++i) {
    m->waypoints[i].t_offset_us = r.u32();
    for (std::size_t j = 0; j < m->joint_count; ++j) m->waypoints[i].q[j] = r.f32();
  }
  for (std::size_t c = 0; c < m->payload_count; ++c) {
    for (float& v : m->payload[c].a) v = r.f32();
    for (float& v : m->payload[c].b) v = r.f32();
    m->payload[c].radius = r.f32();
  }
  return true;
}

bool get(Reader& r, SafetyStatus* m) {
  m->mode = static_cast<SafetyMode>(r.u8());
  m->speed_override_pct = r.u8();
  r.reserved(2);
  m->reasons = r.u32();
  m->min_separation_m = r.f32();
  m->required_separation_m = r.f32();
  m->last_spheres_seq = r.u32();
  m->last_plan_seq = r.u32();
  m->fault_flags = r.u32();
  m->cycle_count = r.u64();
  m->overrun_count = r.u32();
  m->rejected_count = r.u32();
  m->fieldbus_error_count = r.u32();
  return true;
}

template <typename T>
bool decode_as(std::span<const std::uint8_t> in, Payload* out) {
  // Emplace value-initialises the struct, so entries beyond the counts are zero.
  T& m = out->emplace<T>();
  Reader r(in);
  if (!get(r, &m)) return false;
  return r.ok() && r.remaining() == 0;
}

}  // namespace

MsgType type_of(const Payload& payload) {
  switch (payload.index()) {
    case 0: return MsgType::kHeartbeat;
    case 1: return MsgType::kHumanSpheres;
    case 2: return MsgType::kRobotPlan;
    default: return MsgType::kSafetyStatus;
  }
}

bool encode_payload(const Payload& payload, Writer& w) {
  return std::visit(
      [&w](const auto& m) {
        using T = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<T, HumanSpheres> || std::is_same_v<T, RobotPlan>) {
          return put(m, w);
        } else {
          put(m, w);
          return true;
        }
      },
      payload);
}

bool decode_payload(MsgType type, std::span<const std::uint8_t> in, Payload* out) {
  switch (type) {
    case MsgType::kHeartbeat: return decode_as<Heartbeat>(in, out);
    case MsgType::kHumanSpheres: return decode_as<HumanSpheres>(in, out);
    case MsgType::kRobotPlan: return decode_as<RobotPlan>(in, out);
    case MsgType::kSafetyStatus: return decode_as<SafetyStatus>(in, out);
  }
  return false;
}

}  // namespace hybridcell::protocol::detail
