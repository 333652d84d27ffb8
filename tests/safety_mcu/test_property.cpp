// Property on random scenes: whenever the true distance from any sphere to the volume the robot
// can sweep over the horizon is below the required separation, the decision is not RUN.
// "True" volume: densely sampled admissible trajectories (worst case) or the plan followed
// within tolerance and slowed down by braking (plan case), with exact capsule distances.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "hybridcell/safety/geometry.hpp"
#include "hybridcell/safety/safety_monitor.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::safety;

namespace {

constexpr unsigned kSeed = 7151;
constexpr int kScenes = 300;
constexpr int kTrajectories = 24;
constexpr int kSteps = 60;
constexpr std::uint64_t kNow = 50'000'000;

double scene_gap(const RobotModel& m, const JointVector& q, const protocol::HumanSpheres& hs) {
  RobotPose pose;
  forward_kinematics(m, q, &pose);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t h = 0; h < hs.human_count; ++h) {
    for (std::size_t i = 0; i < hs.humans[h].sphere_count; ++i) {
      const protocol::Sphere& s = hs.humans[h].spheres[i];
      for (std::size_t l = 0; l < pose.capsule_count; ++l) {
        best = std::min(best, sphere_capsule_distance(Eigen::Vector3d(s.x, s.y, s.z), s.radius,
                                                      pose.capsules[l]));
      }
    }
  }
  return best;
}

protocol::HumanSpheres random_humans(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  protocol::HumanSpheres hs;
  hs.capture_time_us = kNow;
  hs.human_count = 2;
  for (std::size_t h = 0; h < 2; ++h) {
    const double cx = 1.8 * u(rng), cy = 1.8 * u(rng);
    protocol::Human& hm = hs.humans[h];
    hm.state = protocol::TrackingState::kTracked;
    hm.sphere_count = 24;
    for (std::size_t i = 0; i < 24; ++i) {
      hm.spheres[i] = protocol::Sphere{
          static_cast<float>(cx + 0.25 * u(rng)), static_cast<float>(cy + 0.25 * u(rng)),
          static_cast<float>(0.9 + 0.8 * u(rng)), static_cast<float>(0.08 + 0.04 * u(rng)), 255};
    }
  }
  return hs;
}

}  // namespace

TEST_GROUP(SeparationProperty){};

TEST(SeparationProperty, NeverRunsWhenTheTrueSweptDistanceIsBelowTheRequiredSeparation) {
  std::printf("\n[SeparationProperty] seed %u\n", kSeed);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-1, 1);
  const RobotModel m = testing::load_shipped_robot();
  MonitorConfig cfg;
  cfg.hold_time_us = 0;
  int violations = 0, runs = 0, plans = 0;
  double worst_slack = std::numeric_limits<double>::infinity();
  for (int scene = 0; scene < kScenes; ++scene) {
    SafetyMonitor monitor(m, cfg);
    RobotState s = testing::state_at(m, JointVector{});
    const bool moving = scene % 3 != 0;
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      const JointModel& jm = m.joints[j];
      s.q[j] = 0.5 * (jm.min_rad + jm.max_rad) + 0.4 * (jm.max_rad - jm.min_rad) * u(rng) * 0.5;
      s.qd[j] = moving ? u(rng) * jm.max_speed_rad_s * 0.8 : 0.0;
    }
    const bool with_plan = scene % 2 == 0;
    protocol::RobotPlan plan;
    if (with_plan) {
      plan.joint_count = 6;
      plan.start_time_us = kNow - 100'000;
      plan.waypoint_count = 40;
      for (std::size_t w = 0; w < 40; ++w) {
        const double t = 0.05 * static_cast<double>(w) - 0.1;
        plan.waypoints[w].t_offset_us = static_cast<std::uint32_t>(50'000 * w);
        for (std::size_t j = 0; j < 6; ++j) {
          plan.waypoints[w].q[j] = static_cast<float>(s.q[j] + s.qd[j] * t);
        }
      }
      monitor.accept_plan(plan, kNow);
    }
    const protocol::HumanSpheres hs = random_humans(rng);
    monitor.accept_spheres(hs, kNow);
    CycleInputs in;
    in.now_us = kNow;
    in.robot_read_ok = true;
    in.robot = &s;
    const CycleResult& r = monitor.step(in);
    CHECK_TRUE(r.separation_computed);
    if (r.rollout_source == RolloutSource::kPlan) ++plans;
    const double horizon = r.horizon_s;
    const double tr = m.reaction_time_s + cfg.rollout.extra_reaction_s;

    double true_gap = std::numeric_limits<double>::infinity();
    for (int trial = 0; trial < kTrajectories; ++trial) {
      JointVector q = s.q, v = s.qd, acc{}, dec{}, offset{};
      for (std::size_t j = 0; j < m.joint_count; ++j) {
        const double sign = trial == 0 ? 1 : trial == 1 ? -1 : u(rng);
        acc[j] = sign * m.joints[j].max_accel_rad_s2;
        dec[j] = m.joints[j].max_decel_rad_s2 * (1.0 + 0.3 * (u(rng) + 1));
        offset[j] = cfg.rollout.plan_tolerance_rad * u(rng);
      }
      const double slow = 0.5 + 0.25 * (u(rng) + 1);  // plan case: braking slows the progress
      const double dt = horizon / kSteps;
      for (int i = 0; i <= kSteps; ++i) {
        const double t = dt * i;
        if (r.rollout_source == RolloutSource::kPlan) {
          JointVector qp{}, qdp{};
          CHECK_TRUE(
              sample_plan(plan, 6, kNow + static_cast<std::uint64_t>(t * slow * 1e6), &qp, &qdp));
          for (std::size_t j = 0; j < 6; ++j) q[j] = qp[j] + offset[j];
        } else if (i > 0) {
          for (std::size_t j = 0; j < m.joint_count; ++j) {
            const JointModel& jm = m.joints[j];
            if (t <= tr) {
              v[j] = std::clamp(v[j] + acc[j] * dt, -jm.max_speed_rad_s, jm.max_speed_rad_s);
            } else {
              v[j] -= std::copysign(std::min(std::abs(v[j]), dec[j] * dt), v[j]);
            }
            q[j] += v[j] * dt;
          }
        }
        true_gap = std::min(true_gap, scene_gap(m, q, hs));
      }
    }
    // The computed gap must never be larger than any distance actually reachable.
    // The computed gap never exceeds any distance actually reachable, where it is exact; below
    // the required separation the search stops at the first such gap (separation.hpp).
    if (r.separation.exact) {
      worst_slack = std::min(worst_slack, true_gap - r.separation.min_gap_m);
      CHECK_TRUE(r.separation.min_gap_m <= true_gap + 1e-3);
    } else {
      CHECK_TRUE(r.separation.min_gap_m < r.separation.required_m);
    }
    if (true_gap < r.separation.required_m) {
      ++violations;
      CHECK_TEXT(r.mode != protocol::SafetyMode::kRun, "RUN although a sphere is too close");
    }
    if (r.mode == protocol::SafetyMode::kRun) ++runs;
  }
  std::printf(
      "[SeparationProperty] %d scenes, %d with true gap below required, %d RUN, %d plan "
      "roll-outs, smallest (true - computed) gap %.4f m\n",
      kScenes, violations, runs, plans, worst_slack);
  CHECK_TRUE(violations > kScenes / 10);  // the property is exercised
  CHECK_TRUE(runs > kScenes / 10);        // and the monitor is not simply always stopping
  CHECK_TRUE(plans > kScenes / 4);
}
