// Stop-effect rows (issue 19 §3, docs/reliability.md): kuka_sim's controller behaviour faults
// while the robot really moves, one sample each, end to end over the cell's processes. A long
// motion job drives A1 at 50 % of its rated speed (180 deg/s) with the cell in RUN; then
//   - ignore_stop2, no_brake, slow_brake: the fault, then a commanded STOP (the host falls
//     silent: its data go stale). safety_mcu must FAULT with kReasonStopIneffective and open the
//     hardwired stop; kuka_sim must log stop0 with the drives off and its trace reach standstill;
//   - qd_zero, freeze_state: the fault in RUN. safety_mcu must FAULT with kReasonSpeedMismatch
//     and open the hardwired stop too (the state cannot show whether the arm brakes): stop0;
//   - no fault: a commanded STOP brakes inside the braking envelope and safety_mcu does not FAULT.
// Every time comes from the processes' own logs (CLOCK_MONOTONIC) and kuka_sim's --trace (the
// true motion). No sample is voided: each one meets its bound or the test fails. An attempt
// that a stall of the loaded machine ended first must show a stall's FAULT (fieldbus timeout,
// overrun, the controller's watchdog; checked, else the test fails); it is reported, and the row
// starts again on a fresh rig, at most three attempts in all.
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cell_rig.hpp"
#include "hybridcell/hw/motion_client.hpp"
#include "hybridcell/protocol/messages.hpp"
#include "process_util.hpp"
#include "row_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell::test;
namespace hw = hybridcell::hw;
namespace protocol = hybridcell::protocol;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
// The shipped configuration (config/safety_mcu.conf, config/robots/kr6r900sixx.robot,
// RobotCheckConfig defaults) and the motion of every row: A1 alone at 50 % of 360 deg/s.
constexpr double kControllerReactionS = 0.030;  // reaction_time_s
// safety_mcu's share (app_config.cpp): 2 cycles + fieldbus_timeout_us, no tolerated link error.
constexpr double kReactionS = kControllerReactionS + 2 * kCycleMs / 1000 + 0.0015;  // 39.5 ms
constexpr double kStopAckSlackS = 0.004;   // stop_ack_slack_s
constexpr double kEnvelopeTolRadS = 0.05;  // envelope_tolerance_rad_s
constexpr double kEnvelopeTolFrac = 0.10;  // envelope_tolerance_frac
constexpr int kSpeedMismatchCycles = 5;    // speed_mismatch_cycles
constexpr double kMotionPollMs = 10;       // kuka_sim's motion thread polls its sockets
constexpr double kJobSpeed = 0.5;
constexpr double kV0 = kJobSpeed * 360 * kDeg;  // A1, rad/s
// Envelope (robot_checks.hpp): up to T_r |qd| <= v0 + a T_r, then the path-synchronous ramp to
// zero over T_b. T_b is the roll-out's braking time: the largest over the joints of
// v_after / max_decel and the Annex B STOP 0/1 time less the reaction. A1 dominates:
// (180 + 1500 x 0.0395) deg/s / 650 deg/s^2 = 368 ms (the table gives 0.37 - 0.03 = 0.34 s at
// 66 %; the resting joints, a T_r / d, about 0.12 s).
constexpr double kVAfter = kV0 + 1500 * kDeg * kReactionS;
constexpr double kBrakingS = kVAfter / (650 * kDeg);
// The robot's own stopping data (config/robots/kr6r900sixx.stopping, A1, 100 % payload and
// extension), linear between 33 % and 66 % at 50 %, the stop signal to standstill, reaction
// included: what the integrator's data sheet promises.
constexpr double kAt50 = (0.50 - 0.33) / (0.66 - 0.33);
constexpr double kStop0TimeMs = 1000 * (0.19 + (0.34 - 0.19) * kAt50);  // 267 ms
// (STOP 1 data: 0.20 + (0.37 - 0.20) x 0.5 = 288 ms; every row now ends in STOP 0.)

// Bounds, ms. A stop decided in cycle k is written in k and monitored from cycle k + 1.
// No stop state: FAULT in the first cycle after reaction_time_s + stop_ack_slack_s.
constexpr double kNoAckBoundMs =
    kCycleMs + 1000 * (kControllerReactionS + kStopAckSlackS) + kCycleMs;
// Outside the envelope: by its end at the latest, T_r + T_b after the monitoring began (every
// speed above the tolerance fails there), detected within a cycle.
constexpr double kEnvelopeBoundMs = kCycleMs + 1000 * (kReactionS + kBrakingS) + kCycleMs;
// The monitor builds its envelope from the judged speed at the STOP, the larger of the reported
// qd and the finite difference of q, and that difference may exceed the true speed by up to
// speed_mismatch_rad_s (0.15 rad/s) without a mismatch FAULT (robot_checks.hpp). A faster
// judged v0 lengthens T_b by 0.15 / 650 deg/s^2 = 13 ms. A FAULT for leaving the envelope is
// therefore due by this (seen in CI: slow_brake faulted after 428.0 ms against 415.6 ms).
constexpr double kSpeedMismatchRadS = 0.15;
constexpr double kEnvelopeFaultBoundMs =
    kEnvelopeBoundMs + 1000 * kSpeedMismatchRadS / (650 * kDeg);
// Speed mismatch: the request waits for the motion thread's poll, shows in the next controller
// cycle, is read in the next safety cycle, and faults after speed_mismatch_cycles such reads.
// freeze_state: the first frozen state can still pass (q moved within the window), one more.
constexpr double kMismatchBoundMs =
    kMotionPollMs + kControllerCycleMs + kCycleMs + (kSpeedMismatchCycles - 1) * kCycleMs;
// The output acts in the FAULT cycle; kuka_sim reads the X11 file (or the stop 1 bit) in its
// next cycle.
constexpr double kRobotReactsMs = kCycleMs + kControllerCycleMs;
constexpr int kControlWindowMs = 700;  // > T_r + T_b + 2 cycles (416 ms), standstill included

struct TracePoint {
  std::uint64_t t_us = 0;
  std::string stop;
  bool drives_on = true;
  std::array<double, 6> qd{};
};

// kuka_sim's --trace: `kuka t=S requested=N stop=X drives=on|off q=... qd=a,b,...`.
std::vector<TracePoint> read_trace(const std::string& path) {
  std::vector<TracePoint> out;
  std::istringstream in(slurp(path));
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("kuka t=", 0) != 0) continue;
    TracePoint p;
    p.t_us = static_cast<std::uint64_t>(std::llround(std::atof(l.c_str() + 7) * 1e6));
    const std::size_t s = l.find(" stop="), d = l.find(" drives="), v = l.find(" qd=");
    if (s == std::string::npos || d == std::string::npos || v == std::string::npos) continue;
    p.stop = l.substr(s + 6, l.find(' ', s + 6) - s - 6);
    p.drives_on = l.compare(d + 8, 2, "on") == 0;
    const char* c = l.c_str() + v + 4;
    for (double& x : p.qd) {
      char* end = nullptr;
      x = std::strtod(c, &end);
      c = *end == ',' ? end + 1 : end;
    }
    out.push_back(p);
  }
  return out;
}

bool at_rest(const TracePoint& p) {
  for (const double v : p.qd) {
    if (std::abs(v) > 1e-3) return false;
  }
  return true;
}

// First true standstill at or after `since_us`; 0 if none.
std::uint64_t rest_after(const std::vector<TracePoint>& trace, std::uint64_t since_us) {
  for (const TracePoint& p : trace) {
    if (p.t_us >= since_us && at_rest(p)) return p.t_us;
  }
  return 0;
}

double true_a1_speed_at(const std::vector<TracePoint>& trace, std::uint64_t t_us) {
  double v = 0;
  for (const TracePoint& p : trace) {
    if (p.t_us > t_us) break;
    v = p.qd[0];
  }
  return std::abs(v);
}

RobotEvent robot_event(const CellRig& rig, std::uint64_t since_us, const std::string& stop) {
  for (int i = 0; i < 100; ++i) {
    for (const RobotEvent& e : rig.robot()) {
      if (e.t_us >= since_us && e.stop == stop) return e;
    }
    sleep_ms(5);
  }
  return RobotEvent{};
}

// A field of safety_mcu's mode line stamped `t_us` ("" if none).
std::string mode_line_field(const CellRig& rig, std::uint64_t t_us, const std::string& name) {
  std::istringstream in(rig.mcu_log());
  const std::string stamp = " t_us=" + std::to_string(t_us);
  for (std::string l; std::getline(in, l);) {
    if (l.find("event=mode ") == std::string::npos || l.find(stamp) == std::string::npos) continue;
    const std::size_t at = l.find(" " + name + "=");
    if (at == std::string::npos) return "";
    const std::size_t from = at + name.size() + 2;
    return l.substr(from, l.find(' ', from) - from);
  }
  return "";
}

double ms_between(std::uint64_t from_us, std::uint64_t to_us) {
  return (static_cast<double>(to_us) - static_cast<double>(from_us)) / 1000.0;
}

// safety_mcu's mode lines since `since_us`, for a report: "FAULT 0x20 @+12.0 ms, ...".
std::string modes_since(const CellRig& rig, std::uint64_t since_us) {
  std::string out;
  for (const ModeEvent& e : rig.modes()) {
    if (e.t_us < since_us) continue;
    char buf[80];
    std::snprintf(buf, sizeof buf, "%s%s faults=0x%x @%+.1f ms", out.empty() ? "" : ", ",
                  e.mode.c_str(), e.faults, ms_between(since_us, e.t_us));
    out += buf;
  }
  return out.empty() ? "no mode line" : out;
}

enum class Trigger { kStop, kNone };

struct Row {
  const char* row;
  const char* fault;         // kuka_sim fault kind, "" for the control row
  Trigger after;             // kStop: the host falls silent after the fault
  std::uint32_t expect_bit;  // the FAULT bit the row proves, 0: no FAULT
  double fault_bound_ms;     // STOP (kStop) or injection (kNone) -> FAULT
};

// The FAULT bits a stall of the shared machine sets: a fieldbus timeout, cycle overruns, the
// controller's own heartbeat watchdog.
constexpr std::uint32_t kStallBits =
    protocol::kReasonFieldbus | protocol::kReasonOverrun | protocol::kReasonControllerStopped;

// The first mode line out of RUN since `since_us` must be a stall's FAULT (load_fault): nothing
// else may interrupt a row before its fault is injected.
void check_stall(const CellRig& rig, std::uint64_t since_us, const char* what) {
  const ModeEvent e = rig.wait_mode(
      since_us, [](const ModeEvent& m) { return m.mode != "RUN"; }, 200);
  CHECK_TRUE_TEXT(e.t_us == 0 || load_fault(e),
                  (std::string(what) + ", and not for a stall").c_str());
}

// One sample of a row on a fresh rig. "" when the sample was taken (its CHECKs passed);
// otherwise why a stall of the machine got in the way first (checked to be one; the caller
// starts again on a fresh rig).
std::string run_once(const Row& r) {
  RigOptions o;
  o.proxy = false;
  RobotRigOptions ro;
  ro.hardwired_stop = true;
  ro.sim_trace = true;
  ro.sim_args = {"--initial-q", "-2.9,0,0,0,0,0"};
  CellRig rig(o, ro);
  if (!rig.reach_run(20000)) {
    const std::string out = slurp(rig.dir() + "/safety_mcu.out");
    const std::size_t cut = out.size() > 200 ? out.size() - 200 : 0;
    return "the cell did not reach RUN with the robot released; safety_mcu's output ends: " +
           out.substr(cut);
  }
  hw::MotionClient motion;
  CHECK_TRUE(motion.connect("127.0.0.1", static_cast<std::uint16_t>(rig.motion_port()), 1000) ==
             hw::MotionStatusCode::kOk);
  hw::MotionJob job;  // A1 -2.9 -> 2.9 rad: 1.85 s at 180 deg/s
  job.id = 1;
  job.joint_count = 6;
  hw::Waypoint w;
  w.q[0] = 2.9;
  w.speed = kJobSpeed;
  job.points.push_back(w);
  CHECK_TRUE(motion.send(job) == hw::MotionStatusCode::kOk);
  hw::MotionStatus st;
  bool running = false;
  for (int i = 0; i < 50 && !running; ++i) {
    running = motion.receive(100, &st) == hw::MotionStatusCode::kOk && st.job_id == 1 &&
              st.state == hw::JobState::kRunning;
  }
  CHECK_TRUE_TEXT(running, "kuka_sim never ran the job");
  const std::uint64_t start = mono_us();
  sleep_ms(400);  // the override ramp (accel_time_s 0.25) to full path speed
  const std::uint64_t t0 = mono_us();
  if (rig.mode_now() != "RUN" || !rig.robot_released()) {
    check_stall(rig, start, "the cell left RUN while the robot accelerated");
    return "the cell left RUN while the robot accelerated: " + modes_since(rig, start);
  }
  if (r.fault[0] != '\0') {
    hw::FaultRequest f;
    f.kind = r.fault;
    CHECK_TRUE(motion.send_fault(f) == hw::MotionStatusCode::kOk);
  }
  ModeEvent stop{};
  std::uint64_t from = t0;  // what the FAULT bound counts from
  if (r.after == Trigger::kStop) {
    sleep_ms(40);  // the request reaches the controller (one poll, one cycle)
    if (rig.mode_now() != "RUN") {
      check_stall(rig, t0, "the cell left RUN before the STOP");
      return "the cell left RUN before the STOP: " + modes_since(rig, t0);
    }
    rig.pause_host(true);
    stop = rig.wait_mode(
        t0, [](const ModeEvent& e) { return e.mode != "RUN"; }, 1000);
    CHECK_TRUE_TEXT(stop.t_us != 0, "safety_mcu stayed in RUN with the host silent");
    if (stop.mode != "STOP") {
      CHECK_TRUE_TEXT(load_fault(stop), "a FAULT before the commanded STOP, and not a stall's");
      char why[160];
      std::snprintf(why, sizeof why, "%s before the commanded STOP, faults=0x%x", stop.mode.c_str(),
                    stop.faults);
      return why;
    }
    CHECK_TRUE(stop.reasons & protocol::kReasonHumanDataStale);
    from = stop.t_us;
  }
  // The control row is judged until well after standstill (the envelope ends T_r + T_b after
  // the STOP): a FAULT later than that says nothing about the stop.
  const int judge_ms = r.expect_bit == 0 ? kControlWindowMs : 1500;
  const ModeEvent fault = rig.wait_mode(
      from, [](const ModeEvent& e) { return e.mode == "FAULT"; }, judge_ms);
  sleep_ms(r.expect_bit == 0 ? 100 : 700);  // standstill and the logs
  rig.end_sim();                            // kuka_sim closes its trace
  const std::vector<TracePoint> trace = read_trace(rig.dir() + "/kuka_trace");
  int overruns = 0;  // reported, not voiding: the sample stands either way
  for (const std::uint64_t t : rig.overruns()) overruns += t >= t0 ? 1 : 0;
  std::printf("  %s: A1 at %.1f deg/s (true) when the row began; %d safety_mcu overruns since\n",
              r.row, true_a1_speed_at(trace, t0) / kDeg, overruns);

  if (r.expect_bit == 0) {  // the control row: STOP brakes inside the envelope, no FAULT
    if (fault.t_us != 0 && fault.t_us <= stop.t_us + kControlWindowMs * 1000u) {
      std::printf("  FAULT 0x%x %.1f ms after the STOP: %s\n", fault.faults,
                  ms_between(stop.t_us, fault.t_us), modes_since(rig, stop.t_us).c_str());
      // A fieldbus or overrun FAULT (the loaded machine) came first or with it.
      if ((fault.faults & ~(protocol::kReasonStopIneffective | protocol::kReasonSpeedMismatch)) !=
          0) {
        CHECK_TRUE_TEXT((fault.faults & kStallBits) != 0,
                        "a FAULT of another cause, and not a stall's");
        return "a FAULT of another cause during the stop";
      }
      FAIL("safety_mcu faulted on a controller that braked as commanded");
    }
    const RobotEvent ramp = robot_event(rig, stop.t_us, "stop2_ramping");
    const RobotEvent hold = robot_event(rig, stop.t_us, "stop2_holding");
    CHECK_TRUE_TEXT(ramp.t_us != 0 && hold.t_us != 0, "kuka_sim logged no stop 2");
    const std::uint64_t rest = rest_after(trace, stop.t_us);
    CHECK_TRUE_TEXT(rest != 0, "the trace never reached standstill");
    // The true A1 speed against the envelope the monitor applies from the cycle after the STOP.
    double margin = 1e9;
    for (const TracePoint& p : trace) {
      if (p.t_us < stop.t_us + kCycleMs * 1000 || p.t_us > rest) continue;
      const double t = ms_between(stop.t_us + kCycleMs * 1000, p.t_us) / 1000;
      const double ramp_f =
          t <= kReactionS ? 1.0 : std::max(0.0, 1.0 - (t - kReactionS) / kBrakingS);
      const double bound = kVAfter * ramp_f + kEnvelopeTolRadS + kEnvelopeTolFrac * kVAfter;
      margin = std::min(margin, bound - std::abs(p.qd[0]));
    }
    const double braked_ms = ms_between(stop.t_us, rest);
    row_line(r.row, "STOP -> kuka_sim stop 2 (log)", ms_between(stop.t_us, ramp.t_us),
             kRobotReactsMs, 1, 0);
    row_line(r.row, "STOP -> standstill (trace)", braked_ms, kEnvelopeBoundMs, 1, 0);
    std::printf(
        "  smallest margin of |qd A1| under the envelope %.3f rad/s; no FAULT within %d ms\n",
        margin, kControlWindowMs);
    CHECK_TRUE(margin > 0);
    CHECK_TRUE(ms_between(stop.t_us, ramp.t_us) <= kRobotReactsMs + scheduling_allowance_ms());
    CHECK_TRUE(braked_ms <= kEnvelopeBoundMs + scheduling_allowance_ms());
    return "";
  }

  CHECK_TRUE_TEXT(fault.t_us != 0, "safety_mcu never faulted");
  // Only the row's bit: a fieldbus or overrun FAULT of the loaded machine in the same cycle
  // leaves the branch unproven (and can itself set bit 14, see docs/reliability.md).
  if (fault.faults != r.expect_bit) {
    // Not the row's bit alone: only a stall of the machine (fieldbus timeout, overrun, the
    // controller's watchdog) may add to it or come first; anything else fails the row.
    CHECK_TRUE_TEXT((fault.faults & kStallBits) != 0,
                    "a FAULT with another cause than the row's or a stall's");
    char why[160];
    std::snprintf(why, sizeof why, "FAULT 0x%x, not the row's bit 0x%x alone, %.1f ms after %s",
                  fault.faults, r.expect_bit, ms_between(from, fault.t_us),
                  r.after == Trigger::kStop ? "the STOP" : "the injection");
    std::printf("  %s: %s\n", why, modes_since(rig, from).c_str());
    return why;
  }
  const double fault_ms = ms_between(from, fault.t_us);
  row_line(r.row, r.after == Trigger::kStop ? "STOP -> FAULT" : "fault injected -> FAULT", fault_ms,
           r.fault_bound_ms, 1, 0);
  if (r.after == Trigger::kStop) {
    std::printf("  FAULT faults=0x%x; the STOP line's horizon_s=%s (T_r + T_b here: %.3f s)\n",
                fault.faults, mode_line_field(rig, stop.t_us, "horizon_s").c_str(),
                kReactionS + kBrakingS);
  } else {
    std::printf("  FAULT faults=0x%x\n", fault.faults);
  }
  CHECK_TRUE(fault_ms <= r.fault_bound_ms + scheduling_allowance_ms());

  // Every row's FAULT opens the hardwired stop: an ineffective stop (bit 14) and speeds that
  // disagree with the motion (bit 15, a frozen or lying state hides whether the arm brakes).
  const std::string via = "stop0";
  const RobotEvent braked = robot_event(rig, fault.t_us, via);
  CHECK_TRUE_TEXT(braked.t_us != 0, ("kuka_sim logged no " + via).c_str());
  CHECK_FALSE(braked.drives_on);
  const std::uint64_t rest = rest_after(trace, fault.t_us);
  CHECK_TRUE_TEXT(rest != 0, "the trace never reached standstill");
  const RobotEvent stop0 = robot_event(rig, fault.t_us, "stop0");
  if (r.after != Trigger::kStop && stop0.t_us != 0) {
    std::printf("  the hardwired stop followed %.1f ms after the FAULT (stop0 in kuka_sim's log)\n",
                ms_between(fault.t_us, stop0.t_us));
  }
  const double stop_data_ms = kStop0TimeMs;
  row_line(r.row, "FAULT -> kuka_sim " + via + " (log)", ms_between(fault.t_us, braked.t_us),
           kRobotReactsMs, 1, 0);
  row_line(r.row, "FAULT -> standstill (trace)", ms_between(fault.t_us, rest), stop_data_ms, 1, 0);
  CHECK_TRUE(ms_between(fault.t_us, braked.t_us) <= kRobotReactsMs + scheduling_allowance_ms());
  CHECK_TRUE(ms_between(fault.t_us, rest) <= stop_data_ms + scheduling_allowance_ms());
  return "";
}

// Up to kAttempts samples, each on a fresh rig, until one is measured. An attempt that a stall
// of the shared machine ended first is checked to be one (its FAULT carries a stall's bit) and
// reported; it is no sample of the row's branch, so another rig follows.
void stop_effect_row(const Row& r) {
  constexpr int kAttempts = 3;
  for (int attempt = 1; attempt <= kAttempts; ++attempt) {
    const std::string why = run_once(r);
    if (why.empty()) return;
    std::printf("ROW %s: attempt %d ended in a stall of the machine (%s), checked; a fresh rig\n",
                r.row, attempt, why.c_str());
  }
  FAIL("every attempt ended in a stall of the machine: the row was never measured");
}

}  // namespace

TEST_GROUP(StopEffect){};

TEST(StopEffect, AControllerIgnoringStop2FaultsWithinTheReactionTimeAndTheHardwiredStopHaltsIt) {
  stop_effect_row({"ignore_stop2", "ignore_stop2", Trigger::kStop, protocol::kReasonStopIneffective,
                   kNoAckBoundMs});
}

TEST(StopEffect, AControllerThatDoesNotBrakeFaultsOutsideTheEnvelopeAndTheHardwiredStopHaltsIt) {
  stop_effect_row({"no_brake", "no_brake", Trigger::kStop, protocol::kReasonStopIneffective,
                   kEnvelopeFaultBoundMs});
}

TEST(StopEffect, AControllerBrakingTooSlowlyFaultsOutsideTheEnvelopeAndTheHardwiredStopHaltsIt) {
  stop_effect_row({"slow_brake", "slow_brake", Trigger::kStop, protocol::kReasonStopIneffective,
                   kEnvelopeFaultBoundMs});
}

TEST(StopEffect, AControllerReportingZeroSpeedWhileMovingFaultsAndTheHardwiredStopHaltsIt) {
  stop_effect_row(
      {"qd_zero", "qd_zero", Trigger::kNone, protocol::kReasonSpeedMismatch, kMismatchBoundMs});
}

TEST(StopEffect, AControllerFreezingItsStateFaultsAndTheHardwiredStopHaltsIt) {
  stop_effect_row({"freeze_state", "freeze_state", Trigger::kNone, protocol::kReasonSpeedMismatch,
                   kMismatchBoundMs + kCycleMs});
}

TEST(StopEffect, ACommandedStopWithoutAFaultBrakesInsideTheEnvelopeAndDoesNotFault) {
  stop_effect_row({"no fault (control)", "", Trigger::kStop, 0, 0});
}
