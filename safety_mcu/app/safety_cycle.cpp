#include "safety_cycle.hpp"

#include <variant>

namespace hybridcell::safety::app {
namespace {

protocol::CheckerConfig checker_config(const CycleIoConfig& io) {
  protocol::CheckerConfig c;
  c.expected_source_id = io.host_id;
  c.own_id = io.own_id;
  c.key = io.key;
  c.max_age_us = io.max_frame_age_us;
  c.own_connection_id = io.connection_id;
  c.accepted_types = (1u << static_cast<unsigned>(protocol::MsgType::kHeartbeat)) |
                     (1u << static_cast<unsigned>(protocol::MsgType::kHumanSpheres)) |
                     (1u << static_cast<unsigned>(protocol::MsgType::kRobotPlan));
  return c;
}

// Rejections that say nothing about the channel's health and that anybody on the network can
// produce at will: a repeated, reordered or replayed frame, a forged one, another host session,
// a datagram from a foreign address. They are dropped and counted but never held against the
// host: "a forged or replayed frame never changes the robot's mode" (issue 9). Missing genuine
// data still stops the robot through the watchdog.
bool changes_nothing(protocol::Verdict v) {
  // A frame of another session (replayed from before a restart, or sent to another safety_mcu)
  // is as harmless once refused, and after a restart the live host needs one status frame to
  // learn the new id: its frames until then must not latch FAULT.
  // A capture older than the sensor latency allows is honest data of a stalled sensor path: it
  // is not applied, and the watchdog stops the robot as for missing data.
  return v == protocol::Verdict::kRepeated || v == protocol::Verdict::kOld ||
         v == protocol::Verdict::kForged || v == protocol::Verdict::kWrongConnection ||
         v == protocol::Verdict::kWrongSession || v == protocol::Verdict::kStaleCapture;
}

}  // namespace

SafetyCycle::SafetyCycle(const RobotModel& model, const MonitorConfig& monitor,
                         const CycleIoConfig& io, hw::RobotLink* link,
                         protocol::UdpEndpoint* endpoint)
    : monitor_(model, monitor),
      io_(io),
      link_(link),
      endpoint_(endpoint),
      checker_(checker_config(io)) {}

std::uint32_t SafetyCycle::discard_queued(std::size_t max_datagrams) {
  std::uint32_t n = 0;
  for (; n < max_datagrams; ++n) {
    std::size_t size = 0;
    const protocol::UdpStatus st = endpoint_->receive(rx_buf_, &size);
    if (st == protocol::UdpStatus::kWouldBlock || st == protocol::UdpStatus::kNotOpen) break;
  }
  counters_.discarded_at_start += n;
  return n;
}

std::uint32_t SafetyCycle::drain(std::uint64_t now_us, std::uint64_t protocol_now_us) {
  const std::uint64_t pnow = protocol_now_us == kSameClock ? now_us : protocol_now_us;
  std::uint32_t rejected = 0;
  std::size_t n = 0;
  for (; n < kMaxDatagramsPerCycle; ++n) {
    std::size_t size = 0;
    const protocol::UdpStatus st = endpoint_->receive(rx_buf_, &size);
    if (st == protocol::UdpStatus::kWouldBlock || st == protocol::UdpStatus::kNotOpen) break;
    if (st == protocol::UdpStatus::kForeignSender) {
      ++counters_.ignored;
      continue;
    }
    if (st != protocol::UdpStatus::kOk) {  // larger than any frame: dropped, counted as bad input
      ++rejected;
      continue;
    }
    ++counters_.datagrams;
    const protocol::Verdict v =
        checker_.check(std::span<const std::uint8_t>(rx_buf_.data(), size), pnow, &rx_frame_);
    if (v != protocol::Verdict::kAccept) {
      counters_.last_reject = v;
      if (changes_nothing(v)) {
        ++counters_.ignored;
      } else {
        ++rejected;
      }
      continue;
    }
    if (const auto* s = std::get_if<protocol::HumanSpheres>(&rx_frame_.payload)) {
      monitor_.accept_spheres(*s, now_us, protocol_now_us);
      last_spheres_seq_ = rx_frame_.header.sequence;
      ++counters_.accepted_spheres;
    } else if (const auto* p = std::get_if<protocol::RobotPlan>(&rx_frame_.payload)) {
      monitor_.accept_plan(*p, now_us);
      last_plan_seq_ = rx_frame_.header.sequence;
      ++counters_.accepted_plans;
    } else {
      ++counters_.accepted_heartbeats;
    }
  }
  if (n == kMaxDatagramsPerCycle) ++counters_.drain_limit_hits;
  counters_.rejected += rejected;
  return rejected;
}

void SafetyCycle::send_status(std::uint64_t protocol_now_us, const CycleResult& r) {
  const MonitorCounters& mc = monitor_.counters();
  status_.mode = r.mode;
  status_.reasons = r.reasons;
  status_.min_separation_m = static_cast<float>(r.separation_computed ? r.separation.min_gap_m : 0);
  status_.required_separation_m =
      static_cast<float>(r.separation_computed ? r.separation.required_m : 0);
  status_.speed_override_pct = r.command.override_pct;
  status_.last_spheres_seq = last_spheres_seq_;
  status_.last_plan_seq = last_plan_seq_;
  status_.fault_flags = r.fault_flags;
  status_.cycle_count = mc.cycles;
  status_.overrun_count = mc.overruns;
  status_.rejected_count = counters_.rejected + counters_.ignored;  // all reasons
  status_.fieldbus_error_count = mc.link_errors;

  protocol::FrameHeader h;
  h.source_id = io_.own_id;
  h.destination_id = io_.host_id;
  h.connection_id = io_.connection_id;
  h.echo_connection_id = checker_.has_connection() ? checker_.connection_id() : 0;
  h.timestamp_us = protocol_now_us;
  const auto send_one = [&](const protocol::Payload& p) {
    h.sequence = ++send_seq_;
    std::size_t written = 0;
    if (protocol::encode(h, p, io_.key, tx_buf_, &written) != protocol::DecodeStatus::kOk ||
        endpoint_->send(std::span<const std::uint8_t>(tx_buf_.data(), written)) !=
            protocol::UdpStatus::kOk) {
      ++counters_.send_failures;
    }
  };
  send_one(protocol::Payload{status_});
  if (cycles_ % io_.heartbeat_every_cycles == 0) {
    protocol::Heartbeat hb;
    hb.counter = ++heartbeat_counter_;
    hb.echo_seq = checker_.last_sequence();
    hb.sender_state = static_cast<std::uint8_t>(r.mode);
    send_one(protocol::Payload{hb});
  }
}

const CycleResult& SafetyCycle::run(std::uint64_t now_us, std::uint64_t protocol_now_us,
                                    bool overrun, bool reset_input, bool start_input) {
  ++cycles_;
  CycleInputs in;
  in.now_us = now_us;
  in.protocol_now_us = protocol_now_us;
  in.overrun = overrun;
  in.reset_input = reset_input;
  in.start_input = start_input;
  in.robot_write_ok = last_write_ok_;
  // Frames first: now_us was sampled just before this call, and a frame that arrives while the
  // link read waits would otherwise carry a stamp later than now_us ("from the future" once a
  // slow read or a pre-emption there exceeds max_future_us).
  in.rejected_frames = drain(now_us, protocol_now_us);
  const hw::LinkStatus rs = link_->read(now_us, &robot_);
  in.robot_read_ok = rs == hw::LinkStatus::kOk;
  if (!in.robot_read_ok) {
    ++counters_.link_read_failures;
    counters_.last_link_error = rs;
  }
  in.robot = &robot_;
  const CycleResult& r = monitor_.step(in);
  const hw::LinkStatus ws = link_->write(now_us, r.command);
  last_write_ok_ = ws == hw::LinkStatus::kOk;
  if (!last_write_ok_) {
    ++counters_.link_write_failures;
    counters_.last_link_error = ws;
  }
  send_status(protocol_now_us == kSameClock ? now_us : protocol_now_us, r);
  return r;
}

}  // namespace hybridcell::safety::app
