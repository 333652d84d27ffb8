#include "hybridcell/protocol/checker.hpp"

#include <sodium.h>

#include <cmath>
#include <variant>

namespace hybridcell::protocol {
namespace {

Verdict verdict_of(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::kOk: return Verdict::kAccept;
    case DecodeStatus::kBadVersion: return Verdict::kWrongVersion;
    case DecodeStatus::kMissingTag:
    case DecodeStatus::kBadTag:
    case DecodeStatus::kUnexpectedTag: return Verdict::kForged;
    default: return Verdict::kCorrupt;
  }
}

bool finite_within(float v, float limit) { return std::isfinite(v) && std::fabs(v) <= limit; }

}  // namespace

ReceiverChecker::ReceiverChecker(const CheckerConfig& config) : config_(config) {
  // Idempotent and thread-safe; done here so the first check() does no one-time work.
  // sodium_init returns -1 only when the OS cannot seed its RNG, which HMAC does not use.
  [[maybe_unused]] const int rc = sodium_init();
}

Verdict ReceiverChecker::check(std::span<const std::uint8_t> datagram, std::uint64_t now_us,
                               Frame* out) {
  const DecodeStatus ds = decode(datagram, config_.key, out);
  Verdict v = verdict_of(ds);
  if (ds != DecodeStatus::kOk) {
    ++counters_.by_decode[static_cast<std::size_t>(ds)];
  } else if ((config_.accepted_types & (1u << static_cast<unsigned>(out->header.type))) == 0) {
    v = Verdict::kWrongType;
  } else {
    v = check_session(out->header, now_us);
    if (v == Verdict::kAccept) v = check_values(out->header, out->payload);
  }
  ++counters_.by_verdict[static_cast<std::size_t>(v)];
  if (v != Verdict::kAccept) return v;

  // Only a fully accepted frame moves the session state, so a rejected frame cannot shift the
  // sequence window or hijack the connection.
  const FrameHeader& h = out->header;
  if (!has_connection_ || h.connection_id != connection_id_) {
    if (has_connection_) ++counters_.reconnects;
    has_connection_ = true;
    connection_id_ = h.connection_id;
  } else if (h.sequence > last_seq_ + 1) {
    counters_.lost += h.sequence - last_seq_ - 1;
  }
  last_seq_ = h.sequence;
  last_accept_us_ = now_us;
  return Verdict::kAccept;
}

Verdict ReceiverChecker::check_session(const FrameHeader& h, std::uint64_t now_us) {
  // Without a key the ids are only a plausibility check; with one they are authenticated.
  if (h.source_id != config_.expected_source_id || h.destination_id != config_.own_id) {
    return Verdict::kForged;
  }
  // Before the sequence checks: a frame of another boot may carry any sequence number, and must
  // not be judged as a repetition or an insertion of the live session.
  if (config_.own_connection_id != 0 && h.echo_connection_id != config_.own_connection_id) {
    return Verdict::kWrongSession;
  }
  if (h.sequence == 0) return Verdict::kOld;
  // Repetition before delay: a replayed frame of the live session is old whatever its age, so
  // the safety loop can drop it as harmless instead of counting it as a late frame.
  if (has_connection_ && h.connection_id == connection_id_) {
    if (h.sequence == last_seq_) return Verdict::kRepeated;
    if (h.sequence < last_seq_) return Verdict::kOld;
  }
  if (h.timestamp_us > now_us + config_.max_future_us) return Verdict::kFromFuture;
  if (now_us > h.timestamp_us + config_.max_age_us) return Verdict::kTooOld;
  if (has_connection_ && h.connection_id != connection_id_) {
    // A sender restart picks a new connection id; it is adopted only after the current
    // connection has been silent, so a stray or forged sender cannot take over a live session.
    const bool silent = now_us >= last_accept_us_ + config_.reconnect_after_us;
    return silent ? Verdict::kAccept : Verdict::kWrongConnection;
  }
  if (has_connection_) {
    // Without this bound one inserted frame with a huge sequence number would make every later
    // genuine frame look old until the session is re-established.
    if (h.sequence - last_seq_ > config_.max_sequence_gap) return Verdict::kSequenceJump;
  }
  return Verdict::kAccept;
}

Verdict ReceiverChecker::check_values(const FrameHeader& fh, const Payload& p) const {
  const CheckerConfig& c = config_;
  if (const auto* hs = std::get_if<HumanSpheres>(&p)) {
    // The capture precedes the send: one later than the send would be data from the future,
    // which would look fresh for as long as the stamp lies ahead (issue 18, defect 1).
    if (hs->capture_time_us > fh.timestamp_us + c.max_capture_lead_us) return Verdict::kOutOfRange;
    if (fh.timestamp_us > hs->capture_time_us + c.max_capture_latency_us) {
      return Verdict::kStaleCapture;
    }
    // A tracker unsure by more than half a metre has no usable estimate: absurd, not a Z_d.
    if (hs->tracking_uncertainty_mm > kMaxTrackingUncertaintyMm) return Verdict::kOutOfRange;
    for (std::size_t h = 0; h < hs->human_count; ++h) {
      const Human& hu = hs->humans[h];
      if (static_cast<std::uint8_t>(hu.state) >= kTrackingStateCount) return Verdict::kOutOfRange;
      // A person said to be seen but carried by no sphere would count as nobody.
      const bool seen =
          hu.state == TrackingState::kTracked || hu.state == TrackingState::kOccluded;
      if (seen && hu.sphere_count == 0) return Verdict::kOutOfRange;
      for (std::size_t s = 0; s < hu.sphere_count; ++s) {
        const Sphere& sp = hu.spheres[s];
        if (!finite_within(sp.x, c.max_abs_coordinate_m) ||
            !finite_within(sp.y, c.max_abs_coordinate_m) ||
            !finite_within(sp.z, c.max_abs_coordinate_m) || !std::isfinite(sp.radius) ||
            !(sp.radius > 0.0F) || sp.radius > c.max_sphere_radius_m) {
          return Verdict::kOutOfRange;
        }
      }
    }
    return Verdict::kAccept;
  }
  if (const auto* rp = std::get_if<RobotPlan>(&p)) {
    if (rp->joint_count == 0 && rp->waypoint_count > 0) return Verdict::kOutOfRange;
    std::uint32_t prev = 0;
    for (std::size_t i = 0; i < rp->waypoint_count; ++i) {
      const Waypoint& w = rp->waypoints[i];
      if ((i > 0 && w.t_offset_us <= prev) || w.t_offset_us > c.max_plan_duration_us) {
        return Verdict::kOutOfRange;
      }
      prev = w.t_offset_us;
      for (std::size_t j = 0; j < rp->joint_count; ++j) {
        if (!finite_within(w.q[j], c.max_abs_joint_rad)) return Verdict::kOutOfRange;
      }
    }
    for (std::size_t k = 0; k < rp->payload_count; ++k) {
      const PayloadCapsule& pc = rp->payload[k];
      for (std::size_t i = 0; i < 3; ++i) {
        if (!finite_within(pc.a[i], c.max_payload_extent_m) ||
            !finite_within(pc.b[i], c.max_payload_extent_m)) {
          return Verdict::kOutOfRange;
        }
      }
      if (!std::isfinite(pc.radius) || !(pc.radius > 0.0F) || pc.radius > c.max_sphere_radius_m) {
        return Verdict::kOutOfRange;
      }
    }
    return Verdict::kAccept;
  }
  if (const auto* st = std::get_if<SafetyStatus>(&p)) {
    if (static_cast<std::uint8_t>(st->mode) >= kSafetyModeCount || st->speed_override_pct > 100 ||
        !std::isfinite(st->min_separation_m) || !std::isfinite(st->required_separation_m)) {
      return Verdict::kOutOfRange;
    }
  }
  return Verdict::kAccept;
}

}  // namespace hybridcell::protocol
