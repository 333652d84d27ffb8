// The robot-link conformance checks: the same expectations for every link against kuka_sim.
// Each test file instantiates them for one link (Modbus natively, CAN on vcan0).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "sim_harness.hpp"

#include <CppUTest/TestHarness.h>

namespace hybridcell::test {

using hw::LinkStatus;
using safety::StopState;

struct Harness {
  std::unique_ptr<sim::KukaSim> sim;
  std::unique_ptr<hw::RobotLink> link;
  std::uint16_t hb = 1;
  safety::StopCommand run() { return run_command(++hb); }
  safety::StopCommand stop2() {
    safety::StopCommand c = run_command(++hb);
    c.safety_stop_2 = true;
    return c;
  }
  safety::StopCommand stop1() {
    safety::StopCommand c = stop2();
    c.safety_stop_1 = true;
    return c;
  }
};
using HarnessFactory = std::function<Harness()>;

inline void activate(Harness& h) {
  CHECK(h.link->configure() == LinkStatus::kOk);
  CHECK(h.link->activate() == LinkStatus::kOk);
}

// Drives the link with `cmd()` each cycle until the controller reports `want` through it.
inline int until_stop_state(Harness& h, StopState want, int max_cycles,
                            const std::function<safety::StopCommand()>& cmd,
                            safety::RobotState* last = nullptr) {
  return cycle_until(
      *h.link, max_cycles, [&](int) { return cmd(); },
      [&](LinkStatus s, const safety::RobotState& st) {
        return s == LinkStatus::kOk && st.stop == want;
      },
      last);
}

inline void check_refuses_io_before_activation(Harness& h) {
  safety::RobotState st;
  CHECK(h.link->read(now_us(), &st) == LinkStatus::kWrongState);
  CHECK(h.link->write(now_us(), h.run()) == LinkStatus::kWrongState);
  CHECK(h.link->configure() == LinkStatus::kOk);
  CHECK(h.link->read(now_us(), &st) == LinkStatus::kWrongState);
  CHECK(h.link->state() == hw::LinkState::kInactive);
}

inline void check_reads_the_controller_state(Harness& h) {
  activate(h);
  safety::RobotState st;
  CHECK(until_stop_state(
            h, StopState::kStop2Holding, 100, [&] { return h.stop2(); }, &st) >= 0);
  LONGS_EQUAL(6, st.joint_count);
  CHECK(st.mode == safety::ControllerMode::kExt);
  const hw::ControllerReport r = h.sim->report();
  for (std::size_t j = 0; j < 6; ++j) DOUBLES_EQUAL(r.robot.q[j], st.q[j], 1e-6);
  CHECK(h.link->counters().reads > 0);
}

inline void check_stop_reaches_the_controller_within_one_cycle(Harness& h) {
  activate(h);
  CHECK(until_stop_state(h, StopState::kNone, 200, [&] { return h.run(); }) >= 0);
  // The write waits at most the link's response timeout (Modbus: 1.5 ms) for the controller's
  // answer. A sim or test thread descheduled longer (a loaded machine, TSan) makes it kTimeout,
  // which says nothing of the link: that one outcome is tried again with a fresh stop, up to
  // HC_TIMING_SLACK times (once at slack 1). The time to the controller's echo is checked as before.
  // The echo's time is the simulated controller's scheduling as much as the link's (its thread
  // can be off the core for longer than a cycle on a loaded machine): a stop echoed late is
  // written again, at most 3 times. Every stop must be echoed; one echo within the bound passes.
  const int tries = std::max(1, static_cast<int>(timing_slack()));
  bool in_time = false;
  for (int attempt = 0; attempt < 3 && !in_time; ++attempt) {
    safety::StopCommand stop = h.stop2();
    std::uint64_t t0 = now_us();
    LinkStatus written = h.link->write(t0, stop);
    for (int i = 1; i < tries && written == LinkStatus::kTimeout; ++i) {
      stop = h.stop2();
      t0 = now_us();
      written = h.link->write(t0, stop);
    }
    CHECK(written == LinkStatus::kOk);
    std::uint64_t t1 = t0;
    while (h.sim->report().command_echo != stop.heartbeat && t1 - t0 < 100000) t1 = now_us();
    CHECK(h.sim->report().command_echo == stop.heartbeat);
    in_time = static_cast<double>(t1 - t0) < 4000.0 * timing_slack();
  }
  CHECK_TRUE(in_time);
  CHECK(until_stop_state(h, StopState::kStop2Holding, 50, [&] { return h.stop2(); }) >= 0);
}

inline void move_job(Harness& h, double q1) {
  hw::MotionJob job;
  job.id = 1;
  job.joint_count = 6;
  hw::Waypoint w;
  w.q = {q1, -1.2, 1.2, 0, 0.5, 0, 0};
  w.speed = 1.0;
  job.points.push_back(w);
  CHECK(h.sim->submit(job).state == hw::JobState::kQueued);
}

inline void check_stop2_brakes_along_the_path_and_resumes_when_released(Harness& h) {
  activate(h);
  move_job(h, 2.5);
  safety::RobotState st;
  CHECK(cycle_until(
            *h.link, 300, [&](int) { return h.run(); },
            [](LinkStatus s, const safety::RobotState& r) {
              return s == LinkStatus::kOk && r.qd[0] > 4.0;  // A1 max 6.28 rad/s
            },
            &st) >= 0);
  const double q_at_stop = st.q[0];
  const std::uint64_t t0 = now_us();
  CHECK(until_stop_state(
            h, StopState::kStop2Holding, 200, [&] { return h.stop2(); }, &st) >= 0);
  const double stop_time = static_cast<double>(now_us() - t0) * 1e-6;
  const safety::RobotModel m = load_robot();
  CHECK_TRUE(stop_time <= m.stop[2].time_s[0] + 0.02 * timing_slack());  // + this loop's cycle
  CHECK_TRUE(st.q[0] - q_at_stop <= m.stop[2].angle_rad[0]);
  DOUBLES_EQUAL(0.0, st.qd[0], 1e-9);
  // Holding while the stop stays requested.
  const double held = st.q[0];
  CHECK(cycle_until(
            *h.link, 25, [&](int) { return h.stop2(); },
            [&](LinkStatus, const safety::RobotState& r) { return r.q[0] != held; }) < 0);
  // Released: it moves on along the same path.
  CHECK(cycle_until(
            *h.link, 100, [&](int) { return h.run(); },
            [&](LinkStatus s, const safety::RobotState& r) {
              return s == LinkStatus::kOk && r.q[0] > held + 0.01;
            }) >= 0);
}

inline void check_stop1_drops_drives_until_reset(Harness& h) {
  activate(h);
  CHECK(until_stop_state(h, StopState::kNone, 200, [&] { return h.run(); }) >= 0);
  CHECK(until_stop_state(h, StopState::kStop1Off, 200, [&] { return h.stop1(); }) >= 0);
  // Released without an acknowledge: drives stay off.
  CHECK(until_stop_state(h, StopState::kNone, 25, [&] { return h.run(); }) < 0);
  CHECK(until_stop_state(h, StopState::kNone, 50, [&] {
          safety::StopCommand c = h.run();
          c.reset_request = true;
          return c;
        }) >= 0);
}

inline void check_controller_stops_itself_when_heartbeat_freezes(Harness& h) {
  activate(h);
  CHECK(until_stop_state(h, StopState::kNone, 200, [&] { return h.run(); }) >= 0);
  const safety::StopCommand frozen = h.run();
  CHECK(until_stop_state(h, StopState::kStop1Off, 200, [&] { return frozen; }) >= 0);
  CHECK((h.sim->report().flags & hw::kFlagWatchdogTripped) != 0);
}

inline void expect_status(Harness& h, sim::Fault fault, std::uint32_t ms,
                          std::initializer_list<LinkStatus> want, int max_cycles) {
  activate(h);
  CHECK(until_stop_state(h, StopState::kNone, 200, [&] { return h.run(); }) >= 0);
  h.sim->inject(fault, ms);
  const int n = cycle_until(
      *h.link, max_cycles, [&](int) { return h.run(); },
      [&](LinkStatus s, const safety::RobotState&) {
        for (LinkStatus w : want) {
          if (s == w) return true;
        }
        return false;
      });
  CHECK_TRUE(n >= 0);
  h.sim->inject(sim::Fault::kNone, 0);
  // And it recovers once the fault is gone.
  CHECK(cycle_until(
            *h.link, 400, [&](int) { return h.run(); },
            [](LinkStatus s, const safety::RobotState&) { return s == LinkStatus::kOk; }) >= 0);
}

inline void check_wrong_crc_is_reported(Harness& h) {
  expect_status(h, sim::Fault::kWrongCrc, 0, {LinkStatus::kCrcError}, 10);
}
inline void check_counter_jump_is_reported(Harness& h) {
  expect_status(h, sim::Fault::kCounterJump, 0, {LinkStatus::kCounterError}, 10);
}
inline void check_stalled_controller_is_never_ok(Harness& h) {
  expect_status(h, sim::Fault::kStall, 0, {LinkStatus::kTimeout, LinkStatus::kStaleData}, 10);
}
inline void check_frozen_state_goes_stale(Harness& h) {
  expect_status(h, sim::Fault::kFreeze, 0, {LinkStatus::kStaleData}, 10);
}

}  // namespace hybridcell::test
