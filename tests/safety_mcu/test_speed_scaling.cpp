// Speed scaling (issue 21): the lambda search, its rate limit and hysteresis, the rate bound of
// the commanded overrides, the verified speed, and properties of the scaled roll-outs, all
// with injected time. Seeds are fixed and printed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/rate_bound.hpp"
#include "hybridcell/safety/safety_monitor.hpp"
#include "hybridcell/safety/speed_scaling.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;
using protocol::SafetyMode;

namespace {

constexpr std::uint64_t kCycle = 4000;  // µs
const JointVector kPosture{0.0, -1.2, 1.4, 0, 0.6, 0};

// A plan that turns A1 at `v` rad/s through `s` (from 1 s before now for 3 s, 61 waypoints);
// the other joints hold.
protocol::RobotPlan a1_plan(const RobotState& s, double v, std::uint64_t now_us) {
  protocol::RobotPlan p;
  p.joint_count = 6;
  p.start_time_us = now_us - 1'000'000;
  p.waypoint_count = 61;
  for (std::size_t w = 0; w < 61; ++w) {
    const double t = 0.05 * static_cast<double>(w);
    p.waypoints[w].t_offset_us = static_cast<std::uint32_t>(std::llround(t * 1e6));
    for (std::size_t j = 0; j < 6; ++j) {
      p.waypoints[w].q[j] = static_cast<float>(s.q[j] + (j == 0 ? v * (t - 1.0) : 0.0));
    }
  }
  return p;
}

struct Scene {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  Scene() {
    config.speed_scaling = true;
    config.hold_time_us = 0;
  }
  // One cycle of a fresh monitor: A1 at `speed` x max speed, on a plan when `plan`, one person
  // at (0, y).
  CycleResult first_cycle(double speed, bool plan, double y) const {
    SafetyMonitor m(model, config);
    RobotState s = testing::state_at(model, kPosture);
    s.qd[0] = speed * model.joints[0].max_speed_rad_s;
    const std::uint64_t now = 10'000'000;
    if (plan) m.accept_plan(a1_plan(s, s.qd[0], now), now);
    m.accept_spheres(testing::human_at(0.0, y, now), now);
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    return m.step(in);
  }
};

}  // namespace

TEST_GROUP(SpeedScaling) { Scene scene; };

TEST(SpeedScaling, AFarPersonLeavesTheFullSpeed) {
  for (const bool plan : {true, false}) {
    const CycleResult r = scene.first_cycle(0.5, plan, 4.0);
    LONGS_EQUAL(100, r.scaling.allowed_pct);
    LONGS_EQUAL(1, r.scaling.probes);  // lambda = 1 passed: nothing more to search
    CHECK(r.mode == SafetyMode::kRun);
    LONGS_EQUAL(100, r.command.override_pct);
    CHECK_FALSE(r.command.safety_stop_2);
  }
}

TEST(SpeedScaling, TheFractionNeverRisesAsThePersonComesCloser) {
  for (const bool plan : {true, false}) {
    for (const double speed : {0.0, 0.5, 0.9}) {
      int last = 100;
      int distinct = 0;
      for (double y = 3.5; y > 0.5; y -= 0.02) {
        const CycleResult r = scene.first_cycle(speed, plan, y);
        const int pct = r.scaling.allowed_pct;
        CHECK_TEXT(pct <= last, "a closer person gave a larger speed fraction");
        CHECK(r.scaling.probes <= 2 + kScalingMaxIterations);
        if (pct != last) ++distinct;
        last = pct;
      }
      CHECK(last == 0);  // at 0.5 m nothing runs
      CHECK(distinct >= 1);
    }
  }
}

TEST(SpeedScaling, StopsWhenEvenTheSmallestFractionFails) {
  // Without a plan, right after 100 % was in force, lambda_min still allows the program to
  // accelerate during the override ramp: at 1.5 m that fails although the stop roll-out alone
  // (bimodal) clears.
  const CycleResult r = scene.first_cycle(0.0, false, 1.5);
  LONGS_EQUAL(0, r.scaling.allowed_pct);
  CHECK(r.mode == SafetyMode::kStop);
  CHECK(r.reasons & protocol::kReasonSeparation);
  CHECK_TRUE(r.command.safety_stop_2);
  CHECK_TRUE(r.separation.min_gap_m < r.separation.required_m);  // lambda_min's comparison
  Scene bimodal;
  bimodal.config.speed_scaling = false;
  const CycleResult b = bimodal.first_cycle(0.0, false, 1.5);
  CHECK(b.mode == SafetyMode::kRun);
  // And where lambda_min passes, there is no STOP.
  const CycleResult far = scene.first_cycle(0.0, true, 1.0);
  CHECK(far.scaling.allowed_pct >= scene.config.scaling.min_fraction * 100 - 1e-9);
  CHECK(far.mode != SafetyMode::kStop);
}

TEST(SpeedScaling, ReportsTheSlowestFractionsClearanceForTheResumeMargin) {
  int between = 0;
  for (double y = 3.0; y > 0.3; y -= 0.02) {
    const CycleResult r = scene.first_cycle(0.5, true, y);  // A1 moving on its plan
    if (r.scaling.allowed_pct == 0) {
      CHECK(std::isinf(r.scaling.floor_clearance_m) && r.scaling.floor_clearance_m < 0);
    } else if (r.scaling.allowed_pct == 100) {
      DOUBLES_EQUAL(r.scaling.gap_m - r.scaling.required_m, r.scaling.floor_clearance_m, 1e-12);
    } else {
      CHECK(r.scaling.floor_clearance_m >= 0);
      ++between;
    }
  }
  CHECK(between >= 1);
}

namespace {

// Cycles of one monitor with the robot at rest on a hold plan and one person at (0, y).
struct Hover {
  const Scene& scene;
  SafetyMonitor m;
  RobotState s;
  std::uint64_t now = 10'000'000;
  std::uint16_t heartbeat = 0;
  explicit Hover(const Scene& sc) : scene(sc), m(sc.model, sc.config) {
    s = testing::state_at(sc.model, kPosture);
  }
  CycleResult run(double y, double seconds) {
    CycleResult r;
    for (int i = 0; i < static_cast<int>(seconds * 1e6 / kCycle); ++i) {
      now += kCycle;
      m.accept_plan(a1_plan(s, 0.0, now), now);
      m.accept_spheres(testing::human_at(0.0, y, now), now);
      CycleInputs in;
      in.now_us = now;
      in.robot_read_ok = true;
      s.command_echo = heartbeat;  // a controller that takes every command
      in.robot = &s;
      r = m.step(in);
      heartbeat = r.command.heartbeat;
    }
    return r;
  }
};

// Where the slowest fraction clears by 2-6 cm with the robot at rest on its plan.
double hover_y(const Scene& scene) {
  for (double y = 3.0; y > 0.0; y -= 0.005) {
    const CycleResult r = scene.first_cycle(0.0, true, y);
    if (r.scaling.allowed_pct > 0 && r.scaling.floor_clearance_m > 0.02 &&
        r.scaling.floor_clearance_m < 0.06) {
      return y;
    }
  }
  FAIL("no place where the slowest fraction clears by 2-6 cm");
  return 0;
}

}  // namespace

TEST(SpeedScaling, AResumeMarginIsJudgedOnTheSlowestFraction) {
  const double y = hover_y(scene);
  const double inside = y - 0.3;  // 0.3 m closer: even lambda_min fails
  Scene with_margin;
  with_margin.config.resume_age_margin_us = 50'000;  // 0.08 m
  with_margin.config.hold_time_us = 200'000;
  Hover h(with_margin);
  CHECK(h.run(3.0, 1.0).mode != SafetyMode::kStop);
  CHECK(h.run(inside, 0.1).mode == SafetyMode::kStop);
  const CycleResult hover = h.run(y, 2.0);
  CHECK(hover.mode == SafetyMode::kStop);
  LONGS_EQUAL(protocol::kReasonHoldTime, hover.reasons);
  CHECK(h.m.counters().resume_deferred_cycles > 400);
  CHECK(h.run(3.0, 0.3).mode != SafetyMode::kStop);  // clear by more: resumes after the hold
  // Without the margin the same place resumes after the hold time.
  Scene without;
  without.config.hold_time_us = 200'000;
  Hover w(without);
  w.run(3.0, 1.0);
  CHECK(w.run(inside, 0.1).mode == SafetyMode::kStop);
  CHECK(w.run(y, 0.3).mode != SafetyMode::kStop);
}

namespace {

// The scaled roll-out of one lambda on its own: the intervals of `r` up to the first one that
// reaches the advance A(lambda), searched without the prefix bookkeeping. The margin gap -
// required (negative when below it, or when the roll-out does not reach A).
double own_margin(const RobotModel& model, const MonitorConfig& c, const Rollout& r,
                  const HumanSnapshot& humans, double advance_s, double horizon_s) {
  const double need_us = r.plan_last_us + advance_s * 1e6;
  Rollout own = r;
  std::size_t k = 0;
  while (k < r.interval_count && r.posture_time_us[k + 1] < need_us) ++k;
  if (k >= r.interval_count) return -std::numeric_limits<double>::infinity();
  own.interval_count = own.stop_interval_count = k + 1;
  own.horizon_s = horizon_s;
  SeparationWorkspace ws;
  SeparationResult out;
  compute_separation(model, c.separation, own, humans, 0.0, &ws, &out);
  return out.exact ? out.min_gap_m - out.required_m : -1.0;
}

}  // namespace

TEST(SpeedScaling, TheFractionIsNeverAboveWhatAnIndependentScanAllows) {
  const RobotModel& m = scene.model;
  const MonitorConfig& c = scene.config;
  SpeedScaling scaling(
      m, c.scaling, c.separation, c.rollout,
      SpeedEnvelopeConfig{c.robot_checks.envelope_tolerance_rad_s, c.scaling.speed_tolerance},
      c.speed_tolerance);
  int compared = 0, slowed = 0;
  for (const double speed : {0.3, 0.9}) {
    for (double y = 0.8; y < 2.2; y += 0.1) {
      RobotState s = testing::state_at(m, kPosture);
      s.qd[0] = speed * m.joints[0].max_speed_rad_s;
      const std::uint64_t now = 10'000'000;
      PlanInput plan;
      plan.present = true;
      plan.received_us = now;
      plan.plan = a1_plan(s, s.qd[0], now);
      HumanSnapshot humans;
      make_snapshot(testing::human_at(0.0, y, now), &humans);
      // The monitor's own wiring, for a fresh monitor (rate bound 1, schedule 1).
      Rollout r;
      compute_rollout(m, c.rollout, s, plan, now, &r);
      CHECK(r.source == RolloutSource::kPlan);
      ScalingInput in;
      in.reaction_s = m.reaction_time_s + c.rollout.extra_reaction_s;
      in.stop_horizon_s = r.horizon_s;
      scaling.path_speed(plan.plan, r, &in);
      const double to_us = scaling.plan_extension_to_us(in, r);
      if (to_us > r.plan_to_us) (void)extend_plan_rollout(m, c.rollout, plan, to_us, 16, &r);
      SeparationPrefix prefix;
      prefix.floor_m = scaling.least_required_m(in);
      SeparationWorkspace ws;
      SeparationResult sep;
      compute_separation(m, c.separation, r, humans, 0.0, Payload{}, &ws, &sep, &prefix);
      ScalingResult found;
      scaling.search(in, s, r, sep, prefix, &found);
      // Brute force over every whole percent, each with its own separation search.
      int best = 0;
      for (int pct = scaling.min_pct(); pct <= 100; ++pct) {
        const ScaledCheck ch = scaling.check(static_cast<std::uint8_t>(pct), in, s, r, sep, prefix);
        if (own_margin(m, c, r, humans, ch.advance_s, ch.horizon_s) >= 0) {
          best = pct;
        }
      }
      CHECK_TEXT(found.allowed_pct <= best, "the search allowed more than the separation does");
      if (found.allowed_pct > 0) {
        const ScaledCheck ch = scaling.check(found.allowed_pct, in, s, r, sep, prefix);
        CHECK(own_margin(m, c, r, humans, ch.advance_s, ch.horizon_s) >= 0);
      }
      ++compared;
      if (found.allowed_pct > 0 && found.allowed_pct < 100) ++slowed;
    }
  }
  CHECK(compared == 28);
  CHECK(slowed >= 3);  // the scan did cover the band where the robot is slowed
}

// ---- The commanded fraction: rate limit and hysteresis -------------------------------------

TEST_GROUP(FractionCommand) {
  SpeedScalingConfig config;  // rise 0.5 / s, hysteresis 0.05, lambda_min 0.1
  std::uint64_t now = 1'000'000;
  std::uint8_t cycle(FractionCommand * f, std::uint8_t allowed) {
    now += kCycle;
    return f->update(allowed, now);
  }
};

TEST(FractionCommand, LowersTheCommandedFractionAtOnce) {
  FractionCommand f(config);
  LONGS_EQUAL(100, cycle(&f, 100));
  LONGS_EQUAL(37, cycle(&f, 37));
  LONGS_EQUAL(12, cycle(&f, 12));
}

TEST(FractionCommand, RaisesTheCommandedFractionNoFasterThanTheRiseRate) {
  FractionCommand f(config);
  LONGS_EQUAL(20, cycle(&f, 20));
  int last = 20;
  int cycles = 0;
  while (last < 100 && cycles < 1000) {
    const int pct = cycle(&f, 100);
    CHECK(pct - last <= 1);  // 0.5 / s x 4 ms = 0.2 points a cycle
    last = pct;
    ++cycles;
  }
  // 80 points at 50 points per second: 1.6 s, 400 cycles (whole percents floor the fraction).
  CHECK(cycles >= 399 && cycles <= 401);
}

TEST(FractionCommand, DoesNotRaiseForLessThanTheHysteresis) {
  FractionCommand f(config);
  LONGS_EQUAL(50, cycle(&f, 50));
  for (int i = 0; i < 500; ++i) LONGS_EQUAL(50, cycle(&f, 54));  // 4 points more: not enough
  for (int i = 0; i < 500; ++i) cycle(&f, 56);                   // 6 points: rises ...
  LONGS_EQUAL(56, f.pct());                                      // ... up to what is allowed
}

TEST(FractionCommand, StartsAtTheAllowedFractionAfterAStop) {
  FractionCommand f(config);
  LONGS_EQUAL(80, cycle(&f, 80));
  LONGS_EQUAL(0, cycle(&f, 0));  // a STOP
  LONGS_EQUAL(60, cycle(&f, 60));
}

// ---- The rate bound of the commanded overrides -------------------------------------------

TEST_GROUP(OverrideRateBound) {
  static constexpr double kDelay = 0.042;
  OverrideRateBound bound{4.0, 1.5, kDelay};  // ramp 0.25 s, stops brake at 1.5 / s
  std::uint64_t now = 1'000'000;
  // Runs `seconds` of cycles commanding `pct` (or a stop); the bound after each cycle's update.
  double run(double seconds, std::uint8_t pct, bool stop = false) {
    const auto n = static_cast<int>(std::lround(seconds * 1e6 / kCycle));
    for (int i = 0; i < n; ++i) {
      now += kCycle;
      bound.update(now);
      bound.commanded(now, pct, stop);
    }
    return bound.bound();
  }
};

TEST(OverrideRateBound, ALoweredOverrideCountsOnlyOnceInForceThenFallsAtTheRampRate) {
  run(0.2, 100);
  DOUBLES_EQUAL(1.0, bound.bound(), 1e-12);
  run(0.040, 30);  // not yet certainly in force: the robot may still run at 100 %
  DOUBLES_EQUAL(1.0, bound.bound(), 1e-12);
  run(0.100, 30);  // 0.14 s after the lowering: in force for 0.098 s, ramping at 4 / s
  DOUBLES_EQUAL(1.0 - 4.0 * (0.140 - 0.044), bound.bound(), 4.0 * 0.004 + 1e-9);
  run(0.2, 30);
  DOUBLES_EQUAL(0.30, bound.bound(), 1e-12);
}

TEST(OverrideRateBound, ARaisedOverrideCountsAtOnce) {
  run(1.0, 30);
  DOUBLES_EQUAL(0.30, bound.bound(), 1e-12);
  now += kCycle;
  bound.update(now);
  bound.commanded(now, 80, false);
  now += kCycle;
  bound.update(now);
  DOUBLES_EQUAL(0.80, bound.bound(), 1e-12);
}

TEST(OverrideRateBound, AStopLowersTheBoundNoFasterThanTheSlowestBrake) {
  run(0.2, 100);
  run(0.3, 0, true);  // in force after 0.042 s, then braking at >= 1.5 / s, not 4 / s
  DOUBLES_EQUAL(1.0 - 1.5 * (0.3 - 0.044), bound.bound(), 1.5 * 0.004 + 1e-9);
  // The schedule does not foresee a faster fall while a stop may be in force.
  DOUBLES_EQUAL(bound.bound(), bound.schedule(now), 1e-12);
}

TEST(OverrideRateBound, TheScheduleForeseesTheRampOfOverridesAlreadyCommanded) {
  run(0.2, 100);
  run(0.02, 40);  // lowered 20 ms ago: in force within the delay, then the ramp
  const double h1 = bound.schedule(now);
  DOUBLES_EQUAL(1.0 - 4.0 * 0.016, h1, 1e-9);  // 100 % superseded 16 ms ago
  // It is what the bound then does: never above h1 - rho (t - delay).
  const std::uint64_t t0 = now;
  for (int i = 0; i < 100; ++i) {
    const double t = static_cast<double>(now + kCycle - t0) * 1e-6;
    run(0.004, 40);
    CHECK(bound.bound() <= std::max(0.4, std::min(1.0, h1 - 4.0 * (t - kDelay))) + 1e-9);
  }
}

// ---- Verified speed ----------------------------------------------------------------------

namespace {

// The robot drives an A1 plan through the posture at path rate `rate(t)` (t since the start,
// s); the host re-anchors its plan window at the robot every 48 ms. One person at (0, y).
struct ScriptedArm {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
  SafetyMonitor* monitor = nullptr;
  RobotState s = testing::state_at(model, kPosture);
  double v = 0.8 * model.joints[0].max_speed_rad_s;  // A1 at path rate 1
  std::uint64_t now = 10'000'000;
  std::uint16_t heartbeat = 0;
  double t = 0;
  explicit ScriptedArm(double a1_start = -2.0) {
    config.speed_scaling = true;
    config.hold_time_us = 0;
    // The commanded fraction stays where it was lowered to (a person standing still would let
    // it rise again once the robot is believed slower).
    config.scaling.rise_per_s = 0.01;
    monitor = new SafetyMonitor(model, config);
    s.q[0] = a1_start;
  }
  ~ScriptedArm() { delete monitor; }
  ScriptedArm(const ScriptedArm&) = delete;
  ScriptedArm& operator=(const ScriptedArm&) = delete;
  const CycleResult& step(double rate, double y) {
    now += kCycle;
    t += static_cast<double>(kCycle) * 1e-6;
    s.qd[0] = rate * v;
    s.q[0] += s.qd[0] * static_cast<double>(kCycle) * 1e-6;
    s.command_echo = heartbeat;
    if ((now / kCycle) % 12 == 0 || t < 0.005) monitor->accept_plan(a1_plan(s, v, now), now);
    monitor->accept_spheres(testing::human_at(0.0, y, now), now);
    CycleInputs in;
    in.now_us = now;
    in.robot_read_ok = true;
    in.robot = &s;
    const CycleResult& r = monitor->step(in);
    heartbeat = r.command.heartbeat;
    return r;
  }
};

// A distance at which the first cycle slows the arm (A1 at -2 rad, moving towards the person).
double slowing_distance() {
  for (double y = 2.5; y > 0.6; y -= 0.005) {
    ScriptedArm arm;
    const CycleResult& r = arm.step(1.0, y);
    if (r.mode == SafetyMode::kSlow && r.command.override_pct <= 85) return y;
  }
  return 0;
}

}  // namespace

TEST_GROUP(VerifiedSpeed){};

TEST(VerifiedSpeed, AControllerIgnoringTheLoweredOverrideIsStoppedWithinTheReactionTimeAndRamp) {
  const double y = slowing_distance();
  CHECK(y > 0);
  ScriptedArm arm;
  const CycleResult& first = arm.step(1.0, y);
  CHECK(first.mode == SafetyMode::kSlow);
  const double lambda = first.command.override_pct / 100.0;
  const double tr = arm.model.reaction_time_s + arm.config.rollout.extra_reaction_s;
  const double rho = 1.0 / arm.config.scaling.override_ramp_s;
  double stopped_at = -1;
  std::uint32_t reasons = 0;
  for (int i = 0; i < 200 && stopped_at < 0; ++i) {
    const CycleResult& r = arm.step(1.0, y);  // keeps path rate 1 whatever the override
    if (r.mode == SafetyMode::kStop) {
      stopped_at = arm.t;
      reasons = r.reasons;
    }
  }
  CHECK_TEXT(reasons & protocol::kReasonSpeedNotReduced, "stopped, but not for the speed");
  // Not before the override could be in force; by the time the ramp to lambda is over (plus
  // the finite difference's window and the verified tolerance's head start).
  CHECK(stopped_at > tr);
  CHECK(stopped_at <= tr + (1.0 - lambda) / rho + (kSpeedWindow + 2) * kCycle * 1e-6);
  // A controller that goes on ignoring the STOP too: the stop-effect monitor latches FAULT.
  bool fault = false;
  for (int i = 0; i < 50 && !fault; ++i) {
    const CycleResult& r = arm.step(1.0, y);
    fault = r.mode == SafetyMode::kFault && (r.fault_flags & protocol::kReasonStopIneffective);
  }
  CHECK_TRUE(fault);
}

TEST(VerifiedSpeed, AControllerThatSlowsAlongTheRampKeepsRunning) {
  const double y = slowing_distance();
  ScriptedArm arm;
  const double tr_ctrl = arm.model.reaction_time_s;
  const double rho = 1.0 / arm.config.scaling.override_ramp_s;
  double rate = 1.0;
  std::uint8_t commanded = 100;
  std::uint64_t lowered_at = 0;
  for (int i = 0; i < 120; ++i) {
    const CycleResult& r = arm.step(rate, y);
    CHECK_FALSE(r.reasons & protocol::kReasonSpeedNotReduced);
    CHECK(r.mode != SafetyMode::kFault);
    // The controller: the override in force after its reaction, ramped at the configured rate.
    if (r.command.override_pct < commanded && lowered_at == 0) lowered_at = arm.now;
    commanded = r.command.safety_stop_2 ? 0 : r.command.override_pct;
    arm.s.stop = r.command.safety_stop_2 ? StopState::kStop2Ramping : StopState::kNone;
    if (lowered_at != 0 && static_cast<double>(arm.now - lowered_at) * 1e-6 > tr_ctrl) {
      rate = std::max(commanded / 100.0, rate - rho * static_cast<double>(kCycle) * 1e-6);
    }
  }
  CHECK(lowered_at != 0);
  LONGS_EQUAL(0, arm.monitor->counters().speed_not_reduced);
}

// ---- Properties of the scaled roll-outs ---------------------------------------------------

namespace {

// The rate bound of the header, written out again: h0 until the schedule falls below it,
// then h1 - rho (t - T_r), never below l.
double rate_bound(double t, double tr, double h0, double h1, double l, double rho) {
  return std::min(1.0, std::max(l, std::min(h0, h1 - rho * (t - tr))));
}

}  // namespace

TEST_GROUP(ScaledRollout) {
  RobotModel model = testing::load_shipped_robot();
  MonitorConfig config;
};

TEST(ScaledRollout, APlanScaledRollOutCoversEveryRateProfileItsModelAllows) {
  std::mt19937 rng(2121);
  std::printf("\n[ScaledRollout] seed 2121\n");
  std::uniform_real_distribution<double> u(0, 1);
  SpeedEnvelopeConfig env{config.robot_checks.envelope_tolerance_rad_s,
                          config.scaling.speed_tolerance};
  SpeedScaling scaling(model, config.scaling, config.separation, config.rollout, env,
                       config.speed_tolerance);
  const double rho = 1.0 / config.scaling.override_ramp_s;
  int profiles = 0;
  for (int scene = 0; scene < 300; ++scene) {
    ScalingInput in;
    in.reaction_s = 0.042 + 0.02 * u(rng);
    in.rate_bound = u(rng);
    in.rate_schedule = in.rate_bound + 0.3 * (u(rng) - 0.5);
    in.stop_horizon_s = 0.15 + 0.5 * u(rng);
    in.has_path_speed = true;
    for (std::size_t j = 0; j < 6; ++j)
      in.path_speed_rad_s[j] = u(rng) * model.joints[j].max_speed_rad_s;
    const auto pct = static_cast<std::uint8_t>(10 + static_cast<int>(u(rng) * 90));
    Rollout r;  // only the advance and horizon are read here
    r.source = RolloutSource::kPlan;
    SeparationResult sep;
    SeparationPrefix prefix;
    const ScaledCheck c = scaling.check(pct, in, RobotState{}, r, sep, prefix);
    const double l = verified_rate(model, env, pct / 100.0);
    const double h0 = std::clamp(in.rate_bound, 0.0, 1.0);
    const double tl = h0 <= l ? 0.0 : in.reaction_s + std::max(0.0, (in.rate_schedule - l) / rho);
    const double te = std::max(in.reaction_s, tl) + in.reaction_s + config.scaling.lookahead_s;
    for (int k = 0; k < 20; ++k) {
      // A rate below the bound, a stop taking effect at s in [T_r, T_e], then a linear brake
      // within the braking time of the speeds it starts from.
      const double s = in.reaction_s + u(rng) * (te - in.reaction_s);
      const double frac = 0.7 + 0.3 * u(rng);
      double advance = 0, rate = 0;
      const double dt = 1e-4;
      for (double t = 0; t < s; t += dt) {
        rate = frac * rate_bound(t, in.reaction_s, h0, in.rate_schedule, l, rho);
        advance += rate * dt;
      }
      JointVector v{};
      for (std::size_t j = 0; j < 6; ++j) v[j] = rate * in.path_speed_rad_s[j];
      const double tb = braking_time_s(model, v);
      advance += 0.5 * rate * tb;
      CHECK(advance <= c.advance_s + 1e-6);
      CHECK(s + tb <= c.horizon_s + 1e-6);
      ++profiles;
    }
  }
  LONGS_EQUAL(6000, profiles);
}

TEST(ScaledRollout, AWorstCaseScaledRollOutKeepsEverySampledTrajectoryAtItsGapBound) {
  std::mt19937 rng(2122);
  std::printf("\n[ScaledRollout] seed 2122\n");
  std::uniform_real_distribution<double> u(0, 1);
  SpeedEnvelopeConfig env{config.robot_checks.envelope_tolerance_rad_s,
                          config.scaling.speed_tolerance};
  SpeedScaling scaling(model, config.scaling, config.separation, config.rollout, env,
                       config.speed_tolerance);
  const double rho = 1.0 / config.scaling.override_ramp_s;
  int checked = 0;
  for (int scene = 0; scene < 60; ++scene) {
    RobotState s = testing::state_at(model, kPosture);
    for (std::size_t j = 0; j < 6; ++j) {
      s.q[j] += 0.5 * (u(rng) - 0.5);
      s.qd[j] = (u(rng) - 0.5) * model.joints[j].max_speed_rad_s;
    }
    const std::uint64_t now = 10'000'000;
    HumanSnapshot humans;
    make_snapshot(testing::human_at(0.4 + 1.5 * u(rng), 1.6 * (u(rng) - 0.5), now), &humans);
    Rollout r;
    compute_rollout(model, config.rollout, s, PlanInput{}, now, &r);
    SeparationPrefix prefix;
    prefix.floor_m = -std::numeric_limits<double>::infinity();  // the exact stop gap
    SeparationWorkspace ws;
    SeparationResult sep;
    compute_separation(model, config.separation, r, humans, 0.0, Payload{}, &ws, &sep, &prefix);
    ScalingInput in;
    in.reaction_s = model.reaction_time_s + config.rollout.extra_reaction_s;
    in.rate_bound = u(rng);
    in.rate_schedule = in.rate_bound + 0.2 * (u(rng) - 0.5);
    in.stop_horizon_s = r.horizon_s;
    const auto pct = static_cast<std::uint8_t>(10 + static_cast<int>(u(rng) * 90));
    const ScaledCheck c = scaling.check(pct, in, s, r, sep, prefix);
    const double l = verified_rate(model, env, pct / 100.0);
    const double tr = in.reaction_s;
    const double tl = in.rate_bound <= l ? 0.0 : tr + std::max(0.0, (in.rate_schedule - l) / rho);
    const double te = std::max(tr, tl) + tr + config.scaling.lookahead_s;
    for (int k = 0; k < 10; ++k) {
      // Random accelerations within +-max_accel, speeds within the rate bound after T_r; a stop
      // at s; then every joint ramps to zero within the braking time of the speeds at s.
      const double stop_s = tr + u(rng) * (te - tr);
      JointVector q = s.q, v = s.qd, acc{};
      double gap = std::numeric_limits<double>::infinity();
      const double dt = 0.002;
      const auto measure = [&](const JointVector& posture) {
        RobotPose pose;
        forward_kinematics(model, posture, &pose);
        for (std::size_t l2 = 0; l2 <= model.joint_count; ++l2) {
          const Capsule& cap = pose.capsules[l2];
          for (std::size_t i = 0; i < humans.sphere_count[0]; ++i) {
            const Eigen::Vector3d& p = humans.centre[0][i];
            const Eigen::Vector3d ab = cap.b - cap.a;
            const double w = ab.squaredNorm() > 0
                                 ? std::clamp((p - cap.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0)
                                 : 0.0;
            gap = std::min(gap, (p - (cap.a + w * ab)).norm() - cap.radius - humans.radius[0][i]);
          }
        }
      };
      double t = 0;
      for (; t < stop_s; t += dt) {
        if (static_cast<int>(t / 0.02) != static_cast<int>((t - dt) / 0.02) || t == 0) {
          for (std::size_t j = 0; j < 6; ++j)
            acc[j] = (2.0 * u(rng) - 1.0) * model.joints[j].max_accel_rad_s2;
        }
        for (std::size_t j = 0; j < 6; ++j) {
          // Up to T_r anything within +-max_accel and vcap; then within the rate bound and no
          // faster than the reaction phase could make the joint (the model's assumption).
          const JointModel& jm = model.joints[j];
          const double vcap = std::max(jm.max_speed_rad_s, std::abs(s.qd[j]));
          double hi = vcap, lo = -vcap;
          if (t >= tr) {
            const double cap = rate_bound(t, tr, in.rate_bound, in.rate_schedule, l, rho) * vcap;
            hi = std::min(cap, std::min(s.qd[j] + jm.max_accel_rad_s2 * tr, vcap));
            lo = -std::min(cap, std::min(-s.qd[j] + jm.max_accel_rad_s2 * tr, vcap));
          }
          v[j] = std::clamp(v[j] + acc[j] * dt, std::min(lo, hi), hi);
          q[j] += v[j] * dt;
        }
        measure(q);
      }
      JointVector speed{};
      for (std::size_t j = 0; j < 6; ++j) speed[j] = std::abs(v[j]);
      const double tb = std::max(braking_time_s(model, speed), 1e-3);
      const JointVector v0 = v;
      for (double b = 0; b < tb; b += dt) {
        for (std::size_t j = 0; j < 6; ++j) q[j] += v0[j] * (1.0 - (b + 0.5 * dt) / tb) * dt;
        measure(q);
      }
      CHECK(gap >= c.gap_m - 1e-6);
      ++checked;
    }
  }
  LONGS_EQUAL(600, checked);
}
