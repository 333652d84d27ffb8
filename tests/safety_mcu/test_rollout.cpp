// Roll-out: horizon, worst-case joint boxes and the use of the host's plan.
#include <algorithm>
#include <cmath>
#include <random>

#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/safety/separation.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;

namespace {

constexpr std::uint64_t kNow = 10'000'000;

// A plan that moves every joint at `qd` from 1 s ago for 3 s, sampled every 50 ms; the state's
// posture is the plan's `trail_s` before now (the robot trails the plan's timing).
PlanInput constant_velocity_plan(const RobotModel& m, const RobotState& s, double t0_s = -1.0,
                                 double trail_s = 0.0) {
  PlanInput in;
  in.present = true;
  in.received_us = kNow - 1000;
  protocol::RobotPlan& p = in.plan;
  p.plan_id = 5;
  p.joint_count = static_cast<std::uint8_t>(m.joint_count);
  p.start_time_us = static_cast<std::uint64_t>(static_cast<double>(kNow) + t0_s * 1e6);
  p.waypoint_count = 61;
  for (std::size_t w = 0; w < p.waypoint_count; ++w) {
    const double t = 0.05 * static_cast<double>(w);
    p.waypoints[w].t_offset_us = static_cast<std::uint32_t>(t * 1e6);
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      p.waypoints[w].q[j] = static_cast<float>(s.q[j] + s.qd[j] * (t + t0_s + trail_s));
    }
  }
  return in;
}

}  // namespace

TEST_GROUP(Rollout) {
  RobotModel m = testing::load_shipped_robot();
  RolloutConfig c;
  // A posture away from the limits with A1 turning at 1 rad/s.
  RobotState moving_a1() const {
    RobotState s = testing::state_at(m, JointVector{0.1, -1.2, 1.0, 0, 0.5, 0});
    s.qd[0] = 1.0;
    return s;
  }
};

TEST(Rollout, GrowsTheHorizonWithTheCurrentSpeed) {
  RobotState s = testing::state_at(m, JointVector{});
  const double rest = stopping_horizon_s(m, c, s);
  s.qd[0] = 5.0;
  const double fast = stopping_horizon_s(m, c, s);
  const double tr = m.reaction_time_s + c.extra_reaction_s;
  CHECK_TRUE(rest > tr);
  const JointModel& a1 = m.joints[0];
  const double v = std::min(5.0 + a1.max_accel_rad_s2 * tr, a1.max_speed_rad_s);
  DOUBLES_EQUAL(tr + v / a1.max_decel_rad_s2, fast, 1e-9);
}

TEST(Rollout, CoversEveryAdmissibleJointTrajectoryInItsBoxes) {
  std::mt19937 rng(4242);
  std::printf("\n[Rollout] seed 4242\n");
  std::uniform_real_distribution<double> u(-1, 1);
  for (int scene = 0; scene < 200; ++scene) {
    RobotState s = testing::state_at(m, JointVector{});
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      s.q[j] = u(rng) * 1.5;
      s.qd[j] = u(rng) * m.joints[j].max_speed_rad_s;
    }
    Rollout r;
    compute_rollout(m, c, s, PlanInput{}, kNow, &r);
    CHECK(r.source == RolloutSource::kWorstCase);
    const double tr = m.reaction_time_s + c.extra_reaction_s;
    // Random bang-bang-like trajectories: accelerate anywhere in [-a, a] during the reaction,
    // then brake at a deceleration of at least d.
    for (int trial = 0; trial < 20; ++trial) {
      JointVector q = s.q, v = s.qd;
      JointVector acc{}, dec{};
      for (std::size_t j = 0; j < m.joint_count; ++j) {
        acc[j] = (trial < 2 ? (trial == 0 ? 1 : -1) : u(rng)) * m.joints[j].max_accel_rad_s2;
        dec[j] = m.joints[j].max_decel_rad_s2 * (1.0 + 0.5 * (u(rng) + 1));
      }
      const double dt = r.horizon_s / 400;
      for (int i = 1; i <= 400; ++i) {
        const double t = dt * i;
        const JointVector v_old = v;
        for (std::size_t j = 0; j < m.joint_count; ++j) {
          const JointModel& jm = m.joints[j];
          if (t <= tr) {
            v[j] = std::clamp(v[j] + acc[j] * dt, -std::max(jm.max_speed_rad_s, std::abs(s.qd[j])),
                              std::max(jm.max_speed_rad_s, std::abs(s.qd[j])));
          } else {
            const double step = std::min(std::abs(v[j]), dec[j] * dt);
            v[j] -= std::copysign(step, v[j]);
          }
          q[j] += 0.5 * (v[j] + v_old[j]) * dt;
        }
        const auto k = std::min<std::size_t>(
            static_cast<std::size_t>(t / r.horizon_s * static_cast<double>(r.interval_count)),
            r.interval_count - 1);
        const RolloutInterval& iv = r.intervals[k];
        for (std::size_t j = 0; j < m.joint_count; ++j) {
          const double centre = r.postures[iv.from][j];
          // Euler integration error allowance: a * dt^2.
          CHECK_TRUE(std::abs(q[j] - centre) <= iv.pad_rad[j] + 1e-3);
        }
      }
    }
  }
}

TEST(Rollout, UsesAFreshConsistentPlan) {
  RobotState s = moving_a1();
  const PlanInput plan = constant_velocity_plan(m, s);
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kPlan);
  LONGS_EQUAL(c.intervals + 1, r.posture_count);  // no waypoint kinks: one shared sample each
  // The position tolerance leaves the path time open by +-tolerance / speed: the roll-out runs
  // from the earliest consistent time to the latest plus the horizon.
  DOUBLES_EQUAL(s.q[0] - c.plan_tolerance_rad, r.postures[0][0], 1e-5);
  DOUBLES_EQUAL(s.q[0] + c.plan_tolerance_rad + r.horizon_s * 1.0, r.postures[c.intervals][0],
                1e-5);
}

TEST(Rollout, KeepsThePlanOfARobotThatRampsUpBehindItsTiming) {
  RobotState s = moving_a1();
  const PlanInput plan = constant_velocity_plan(m, s, -1.0, 0.2);  // trailing by 0.2 s
  s.qd[0] = 0.4;                                                  // at 40 % of the rate
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kUsed);
  CHECK_TRUE(r.postures[0][0] <= s.q[0] && s.q[0] + r.horizon_s <= r.postures[c.intervals][0]);
}

TEST(Rollout, KeepsThePlanOfARobotBrakingAlongItsPath) {
  RobotState s = moving_a1();
  s.qd[2] = -0.5;
  const PlanInput plan = constant_velocity_plan(m, s, -1.0, -0.1);  // ahead by 0.1 s
  s.qd[0] = 0.3;
  s.qd[2] = -0.15;
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kUsed);
}

TEST(Rollout, DropsThePlanOfARobotMovingAgainstOrFasterThanItsPath) {
  RobotState s = moving_a1();
  const PlanInput plan = constant_velocity_plan(m, s);
  Rollout r;
  s.qd[0] = -0.5;  // backwards along the path
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kVelocity);
  s.qd[0] = 1.5;  // faster than the plan: a path rate above 1 is not a controller's
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kVelocity);
  s.qd[0] = 0.5;
  s.qd[4] = 0.5;  // off the path's direction
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kVelocity);
}

TEST(Rollout, DropsThePlanOfARobotTrailingItByMoreThanTheLag) {
  RobotState s = moving_a1();
  const PlanInput plan = constant_velocity_plan(m, s, -1.0, c.plan_max_lag_s + 0.05);
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kPosition);
  CHECK(r.source == RolloutSource::kWorstCase);
}

// A controller that drives the plan's path at any path rate in [0, 1] from any consistent state
// stays inside the roll-out's intervals until the horizon ends.
TEST(Rollout, CoversARobotDrivingThePlannedPathAtAnyRate) {
  std::mt19937 rng(777);
  std::printf("\n[Rollout] seed 777\n");
  std::uniform_real_distribution<double> u(0, 1);
  for (int scene = 0; scene < 300; ++scene) {
    // A bent path: two joints change direction every 0.25 s.
    PlanInput plan;
    plan.present = true;
    plan.received_us = kNow;
    protocol::RobotPlan& p = plan.plan;
    p.joint_count = 6;
    p.start_time_us = kNow - 600'000;
    p.waypoint_count = 9;
    for (std::size_t w = 0; w < p.waypoint_count; ++w) {
      p.waypoints[w].t_offset_us = static_cast<std::uint32_t>(w * 250'000);
      for (std::size_t j = 0; j < 6; ++j) {
        const double sign = (w + j) % 2 == 0 ? 1.0 : -1.0;
        p.waypoints[w].q[j] =
            static_cast<float>(w == 0 ? 0.0 : p.waypoints[w - 1].q[j] + sign * 0.2 * u(rng));
      }
    }
    // The robot's true path time: trailing or leading the timing within the window.
    const double lag_s = -c.plan_max_lead_s + (c.plan_max_lag_s + c.plan_max_lead_s) * u(rng);
    double tau = static_cast<double>(kNow) - lag_s * 1e6;
    double lambda = u(rng);
    JointVector q{}, v{};
    CHECK_TRUE(sample_plan(p, 6, static_cast<std::uint64_t>(tau), &q, &v));
    RobotState s = testing::state_at(m, q);
    for (std::size_t j = 0; j < 6; ++j) s.qd[j] = lambda * v[j];
    Rollout r;
    compute_rollout(m, c, s, plan, kNow, &r);
    CHECK(r.plan_verdict == PlanVerdict::kUsed);
    const double span = r.plan_to_us - r.plan_from_us;
    const double dt_s = 0.002;
    for (double t = 0; t <= r.horizon_s; t += dt_s) {
      lambda = std::clamp(lambda + (u(rng) - 0.5), 0.0, 1.0);
      tau += lambda * dt_s * 1e6;
      CHECK_TRUE(sample_plan(p, 6, static_cast<std::uint64_t>(tau), &q, &v));
      const double x = (tau - r.plan_from_us) / span * static_cast<double>(r.interval_count);
      CHECK_TRUE(x >= 0 && x <= static_cast<double>(r.interval_count));
      const auto k = std::min<std::size_t>(static_cast<std::size_t>(x), r.interval_count - 1);
      const RolloutInterval& iv = r.intervals[k];
      const double f = x - static_cast<double>(k);
      for (std::size_t j = 0; j < 6; ++j) {
        const double chord =
            r.postures[iv.from][j] + f * (r.postures[iv.to][j] - r.postures[iv.from][j]);
        CHECK_TRUE(std::abs(q[j] - chord) <= iv.pad_rad[j] + 1e-5);
      }
    }
  }
}

TEST(Rollout, FallsBackToTheWorstCaseWhenThePlanIsStale) {
  RobotState s = testing::state_at(m, JointVector{});
  PlanInput plan = constant_velocity_plan(m, s);
  plan.received_us = kNow - static_cast<std::uint64_t>(c.plan_max_age_s * 1e6) - 1;
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kWorstCase);
}

TEST(Rollout, FallsBackWhenTheMeasuredStateLeavesThePlan) {
  RobotState s = testing::state_at(m, JointVector{});
  const PlanInput plan = constant_velocity_plan(m, s);
  s.q[1] += 2 * c.plan_tolerance_rad;
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kWorstCase);
  s.q[1] -= 2 * c.plan_tolerance_rad;
  s.qd[3] = 1.0;  // moving although the plan holds still
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kWorstCase);
}

TEST(Rollout, FallsBackWhenThePlanIsFasterThanTheRobotCanMove) {
  RobotState s = testing::state_at(m, JointVector{});
  PlanInput plan = constant_velocity_plan(m, s);
  plan.plan.waypoints[22].q[0] += 1.0f;  // a 1 rad jump within 50 ms, inside the horizon
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kWorstCase);
}

TEST(Rollout, FallsBackOnAPlanThatEndsBeforeTheRollOutDoes) {
  RobotState s = moving_a1();
  PlanInput plan = constant_velocity_plan(m, s);
  plan.plan.waypoint_count = 23;  // ends 0.1 s after now: the robot would not stop there
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kShort);
  CHECK(r.source == RolloutSource::kWorstCase);
}

TEST(Rollout, FallsBackOnAPlanForAnotherJointCount) {
  RobotState s = testing::state_at(m, JointVector{});
  PlanInput plan = constant_velocity_plan(m, s);
  plan.plan.joint_count = 7;
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kWorstCase);
}

TEST(Rollout, WidensAnIntervalByAPlanCornerInsideIt) {
  RobotState s = testing::state_at(m, JointVector{});
  PlanInput plan;
  plan.present = true;
  plan.received_us = kNow;
  plan.plan.joint_count = 6;
  plan.plan.start_time_us = kNow;
  plan.plan.waypoint_count = 4;
  // Out and back on A1 within the horizon: the corner at 10 ms falls inside interval 0; then an
  // explicit hold.
  plan.plan.waypoints[1].t_offset_us = 10'000;
  plan.plan.waypoints[1].q[0] = 0.02f;
  plan.plan.waypoints[2].t_offset_us = 20'000;
  plan.plan.waypoints[3].t_offset_us = 2'000'000;
  c.plan_velocity_tolerance_rad_s = 5.0;
  c.plan_max_lag_s = c.plan_max_lead_s = 0;  // the roll-out then starts at now
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kPlan);
  // The corner at 10 ms sits inside one interval; every posture of the plan must stay within
  // that interval's pad of its straight segment.
  for (std::uint64_t t = 0; t <= 20'000; t += 500) {
    JointVector q{}, qd{};
    CHECK_TRUE(sample_plan(plan.plan, 6, kNow + t, &q, &qd));
    const double ts = static_cast<double>(t) * 1e-6;
    const auto k = std::min<std::size_t>(static_cast<std::size_t>(ts / r.horizon_s * c.intervals),
                                         c.intervals - 1);
    const RolloutInterval& iv = r.intervals[k];
    const double u = ts / r.horizon_s * c.intervals - static_cast<double>(k);
    const double chord =
        r.postures[iv.from][0] + u * (r.postures[iv.to][0] - r.postures[iv.from][0]);
    CHECK_TRUE(std::abs(q[0] - chord) <= iv.pad_rad[0] + 1e-6);
  }
}

// Issue 19's example: A1 at 360 deg/s, A2 at 50 deg/s. A path-synchronous stop (KR C4 STOP 1/2)
// brakes A2 over A1's braking time, so A2 travels about 33 deg; braking A2 on its own at
// max_decel gave a 14 deg bound.
TEST(Rollout, BoundsASlowJointByThePathStopOfAFastOne) {
  constexpr double kDeg = 3.141592653589793 / 180;
  c.extra_reaction_s = 0.0095;  // the shipped configuration's share: T_r = 0.0395 s
  RobotState s = testing::state_at(m, JointVector{0.1, -1.2, 1.0, 0, 0.5, 0});
  s.qd[0] = 360 * kDeg;
  s.qd[1] = 50 * kDeg;
  Rollout r;
  compute_rollout(m, c, s, PlanInput{}, kNow, &r);
  double reach = 0;  // farthest A2 gets in its direction of motion
  for (std::size_t k = 0; k < r.interval_count; ++k) {
    const RolloutInterval& iv = r.intervals[k];
    reach = std::max(reach, r.postures[iv.from][1] + iv.pad_rad[1] - s.q[1]);
  }
  const JointModel& a1 = m.joints[0];
  const JointModel& a2 = m.joints[1];
  const double tr = m.reaction_time_s + c.extra_reaction_s;
  const double v2 = s.qd[1] + a2.max_accel_rad_s2 * tr;  // A2 when braking begins
  const double during_reaction = s.qd[1] * tr + 0.5 * a2.max_accel_rad_s2 * tr * tr;
  const double t_s = a1.max_speed_rad_s / a1.max_decel_rad_s2;  // A1 limits the common stop
  const double path_stop = during_reaction + v2 * t_s / 2;
  const double independent = during_reaction + v2 * v2 / (2 * a2.max_decel_rad_s2);
  std::printf("\n[Rollout] A2 bound %.1f deg: path stop %.1f deg, independent braking %.1f deg\n",
              reach / kDeg, path_stop / kDeg, independent / kDeg);
  CHECK_TRUE(reach >= path_stop - 1e-9);
  DOUBLES_EQUAL(33.4, path_stop / kDeg, 0.1);
  DOUBLES_EQUAL(14.0, independent / kDeg, 0.1);
  DOUBLES_EQUAL(tr + t_s, r.horizon_s, 1e-9);
}

// A joint braking path-synchronously decelerates at v / T_s, gentler than its own max_decel:
// its reach at every instant of the horizon is at least that ramp's.
TEST(Rollout, CoversAPathSynchronousStopAtEveryInstant) {
  RobotState s = moving_a1();
  s.qd[0] = m.joints[0].max_speed_rad_s;
  s.qd[2] = -0.4;
  Rollout r;
  compute_rollout(m, c, s, PlanInput{}, kNow, &r);
  const double tr = m.reaction_time_s + c.extra_reaction_s;
  const double t_s = r.horizon_s - tr;
  const double v = -0.4 - m.joints[2].max_accel_rad_s2 * tr;  // A3 speeding up away from 0
  for (int i = 0; i <= 200; ++i) {
    const double t = r.horizon_s * i / 200.0;
    const double tau = std::max(t - tr, 0.0);
    const double q = s.q[2] - 0.4 * std::min(t, tr) -
                     0.5 * m.joints[2].max_accel_rad_s2 * std::pow(std::min(t, tr), 2) +
                     v * tau - 0.5 * (v / t_s) * tau * tau;
    const auto k = std::min<std::size_t>(static_cast<std::size_t>(t / r.horizon_s * c.intervals),
                                         c.intervals - 1);
    const RolloutInterval& iv = r.intervals[k];
    CHECK_TRUE(std::abs(q - r.postures[iv.from][2]) <= iv.pad_rad[2] + 1e-9);
  }
}

// The Annex B table raises the braking time where it is slower than max_decel says, at the
// joint's speed fraction and never below the tabulated time.
TEST(Rollout, NeverBrakesFasterThanTheStoppingDataTable) {
  RobotState s = moving_a1();
  const double before = stopping_horizon_s(m, c, s);
  m.stopping.speed_count = 3;
  m.stopping.speed_fraction = {0.33, 0.66, 1.0};
  m.stopping.axis_count = 3;
  m.stopping.time_s[0] = {0.4, 0.8, 1.2};  // A1: far slower than its max_decel
  const double tr = m.reaction_time_s + c.extra_reaction_s;
  const double v = std::min(1.0 + m.joints[0].max_accel_rad_s2 * tr, m.joints[0].max_speed_rad_s);
  const double p = v / m.joints[0].max_speed_rad_s;
  CHECK_TRUE(p > 0.33 && p < 0.66);
  const double after = stopping_horizon_s(m, c, s);
  CHECK_TRUE(after > before);
  // At least the 33 % row, and A1's own braking part of the 66 % row scaled to its speed.
  CHECK_TRUE(after >= tr + 0.4 - m.reaction_time_s - 1e-12);
  DOUBLES_EQUAL(tr + (0.8 - m.reaction_time_s) * p / 0.66, after, 1e-9);
}

// Issue 19 §2: a plan that starts later says nothing about the motion now.
TEST(Rollout, APlanThatStartsLaterIsNoHoldStill) {
  RobotState s = testing::state_at(m, JointVector{0.1, -1.2, 1.0, 0, 0.5, 0});
  PlanInput plan = constant_velocity_plan(m, s, /*t0_s=*/2.0);  // first waypoint in 2 s
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.plan_verdict == PlanVerdict::kFuture);
  CHECK(r.source == RolloutSource::kWorstCase);
  STRCMP_EQUAL("future", to_string(PlanVerdict::kFuture));
}

// Issue 19 §2: until the stop takes effect the robot may leave its plan with full
// acceleration; the plan's intervals must cover that deviation (then the controller brakes
// along its commanded path, the plan).
TEST(Rollout, CoversARobotThatLeavesThePlanWithFullAccelerationUntilTheStop) {
  c.plan_deviation_by_acceleration = true;
  RobotState s = moving_a1();
  const PlanInput plan = constant_velocity_plan(m, s);
  Rollout r;
  compute_rollout(m, c, s, plan, kNow, &r);
  CHECK(r.source == RolloutSource::kPlan);
  const double a = m.joints[0].max_accel_rad_s2;
  const double tr = m.reaction_time_s + c.extra_reaction_s;
  const double dev = c.plan_velocity_tolerance_rad_s * tr + 0.5 * a * tr * tr;  // at T_r
  for (std::size_t k = 0; k < r.interval_count; ++k) {
    CHECK_TRUE(r.intervals[k].pad_rad[0] >= c.plan_tolerance_rad + dev - 1e-9);
  }
  // Before issue 19 the pad was the position tolerance alone (0.03 rad), short of this.
  CHECK_TRUE(dev > 0.5 * c.plan_tolerance_rad);
}
