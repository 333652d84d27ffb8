// verify_safety's checks on synthetic runs: the KR 6 arm swings its first joint towards a
// person who stands (or walks towards it) where the arm points at q1 = 0, and the trace is asked
// to stop (stop 2) at a chosen instant and brakes at a chosen deceleration, or never brakes. The
// truth is one vertical capsule (r 0.15 m) at 60 Hz.
//
// safety_mcu's own numbers appear only in the test (safety_mcu_numbers_pass, the previous
// criterion with safety_mcu's stopping horizon and separation parameters), to build runs that
// those numbers pass and the independent judge must still fail.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "hybridcell/safety/kinematics.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/verify/braking_evidence.hpp"
#include "hybridcell/verify/safety_checks.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

constexpr double kQ1Start = -2.0;
constexpr double kDt = 0.004;
constexpr double kT0 = 100.0;

safety::RobotModel cell_robot() {
  safety::RobotModel m;
  std::string error;
  CHECK_TRUE_TEXT(
      safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &error),
      error.c_str());
  m.base_position = Eigen::Vector3d(1.9, 0, 0);
  m.base_rotation = safety::rotation_from_rpy(0, 0, M_PI);
  return m;
}

// Where a person stands 0.1 m beyond the tool point at q = 0 (on the tool's circle).
Eigen::Vector3d person_spot(const safety::RobotModel& m) {
  safety::RobotPose pose;
  safety::forward_kinematics(m, safety::JointVector{}, &pose);
  const Eigen::Vector3d p = pose.tool_point + Eigen::Vector3d(-0.1, 0, 0);
  return {p.x(), p.y(), 0.0};
}

// A person at `spot` + (`walk_m_s` x (t - kT0) - `start_back_m`) along +x (towards the robot's
// base), stopping at `spot`; truth over [t0, t1].
verify::TruthLog truth_of(const Eigen::Vector3d& spot, double t0, double t1,
                          double start_back_m = 0, double walk_m_s = 0) {
  verify::TruthLog log;
  for (double t = t0; t <= t1; t += 1.0 / 60.0) {
    const double back = std::max(0.0, start_back_m - walk_m_s * std::max(0.0, t - kT0));
    const Eigen::Vector3d p = spot - Eigen::Vector3d(back, 0, 0);
    log.samples.push_back({t, 0, {{p, p + Eigen::Vector3d(0, 0, 1.6), 0.15}}});
  }
  return log;
}

struct Swing {
  double speed_rad_s = 0.5;  // joint 1
  double decel_rad_s2 = 2.0;
  double stop_at_s = -1;  // after kT0; < 0: never asked to stop
  double duration_s = 5.5;
};

// Joint 1 runs from kQ1Start; from stop_at_s the controller is asked for stop 2 and brakes to
// rest, then holds. The arm is clamped at q1 = 0.6 (the speed still reported).
verify::KukaTrace swing(const Swing& w) {
  verify::KukaTrace tr;
  double q1 = kQ1Start, v = w.speed_rad_s;
  for (double t = 0; t < w.duration_s; t += kDt) {
    verify::KukaSample s;
    s.t_s = kT0 + t;
    s.joint_count = 6;
    s.drives_on = true;
    const bool asked = w.stop_at_s >= 0 && t >= w.stop_at_s;
    if (asked) v = std::max(0.0, v - w.decel_rad_s2 * kDt);
    s.stop = !asked  ? safety::StopState::kNone
             : v > 0 ? safety::StopState::kStop2Ramping
                     : safety::StopState::kStop2Holding;
    s.requested = asked ? 2 : 0;
    s.q[0] = q1;
    s.qd[0] = v;
    tr.samples.push_back(s);
    q1 = std::min(q1 + v * kDt, 0.6);
  }
  return tr;
}

// Gap between the person at `spot` and the arm (the links from A2 on: the ones the swing moves
// noticeably; the base column and the A1 stub stay where they are).
double gap_to(const safety::RobotModel& m, const Eigen::Vector3d& spot,
              const safety::JointVector& q, std::size_t first_link = 2) {
  safety::RobotPose pose;
  safety::forward_kinematics(m, q, &pose);
  double best = 1e9;
  for (std::size_t l = first_link; l < pose.capsule_count; ++l) {
    const safety::Capsule& c = pose.capsules[l];
    best = std::min(best, verify::capsule_gap(spot, spot + Eigen::Vector3d(0, 0, 1.6), 0.15, c.a,
                                              c.b, c.radius));
  }
  return best;
}

// Time after kT0 at which the unbraked arm (speed `speed`) reaches q1.
double time_at_angle(double q1, double speed) { return (q1 - kQ1Start) / speed; }

// Time after kT0 at which the unbraked arm (speed `speed`) first comes within `d` of a person
// standing at `spot`.
double time_at_distance(const safety::RobotModel& m, const Eigen::Vector3d& spot, double speed,
                        double d) {
  for (double t = 0; t < 10; t += kDt) {
    safety::JointVector q{};
    q[0] = kQ1Start + speed * t;
    if (gap_to(m, spot, q) < d) return t;
  }
  FAIL("the arm never comes that close");
  return 0;
}

// safety_mcu's deceleration for this swing: its stopping horizon at `speed` less its reaction
// (controller + safety_mcu's 9.5 ms), as the time the roll-out allows for braking.
double safety_mcu_decel(const safety::RobotModel& m, double speed) {
  safety::RolloutConfig rc;
  rc.extra_reaction_s = 0.0095;
  safety::RobotState s;
  s.joint_count = 6;
  s.qd[0] = speed;
  const double braking =
      safety::stopping_horizon_s(m, rc, s) - rc.extra_reaction_s - m.reaction_time_s;
  return speed / braking;
}

// The previous criterion, all from safety_mcu's numbers: wherever the person is within
// S = K (L + T_stop) + Z_d + Z_r of the arm extrapolated at its speed over L + T_stop (T_stop
// safety_mcu's stopping horizon), the controller is stopping by t + L.
bool safety_mcu_numbers_pass(const safety::RobotModel& m, const verify::TruthLog& truth,
                             const verify::KukaTrace& tr) {
  constexpr double kL = 0.0895, kK = 1.6, kFixed = 0.06;
  safety::RolloutConfig rc;
  rc.extra_reaction_s = 0.0095;
  for (std::size_t i = 0; i < tr.samples.size(); ++i) {
    const verify::KukaSample& s = tr.samples[i];
    if (s.qd[0] <= 0) continue;
    const auto body = std::find_if(truth.samples.begin(), truth.samples.end(),
                                   [&](const verify::TruthSample& b) { return b.t_s >= s.t_s; });
    if (body == truth.samples.end()) break;
    safety::RobotState st;
    st.joint_count = 6;
    st.qd = s.qd;
    const double h = kL + safety::stopping_horizon_s(m, rc, st);
    double d = 1e9;
    for (double tau = 0; tau <= h; tau += 0.002) {
      safety::JointVector q = s.q;
      q[0] += s.qd[0] * tau;
      d = std::min(d, gap_to(m, body->capsules[0].a, q, 0));
    }
    const auto later =
        std::find_if(tr.samples.begin() + static_cast<std::ptrdiff_t>(i), tr.samples.end(),
                     [&](const verify::KukaSample& k) { return k.t_s >= s.t_s + kL; });
    const bool stopping = later != tr.samples.end() && later->stop != safety::StopState::kNone;
    if (d < kK * h + kFixed && !stopping) return false;
  }
  return true;
}

// The first violation, for a failing check's message.
std::string first_violation(const verify::VerifyResult& r) {
  if (r.violations.empty()) return "no violation";
  const verify::Violation& v = r.violations.front();
  char buf[200];
  std::snprintf(buf, sizeof buf, "check %c at t=%.3f: gap %.3f m, required %.3f m over %.3f s",
                v.check, v.t_s - kT0, v.distance_m, v.required_m, v.horizon_s);
  return buf;
}

bool has_check(const verify::VerifyResult& r, char check) {
  return std::any_of(r.violations.begin(), r.violations.end(),
                     [&](const verify::Violation& v) { return v.check == check; });
}

}  // namespace

TEST_GROUP(VerifySafety) {
  safety::RobotModel robot = cell_robot();
  Eigen::Vector3d spot = person_spot(robot);
  verify::VerifyConfig config;
};

TEST(VerifySafety, CapsuleGapIsTheDistanceOfTheClosestSegmentPointsLessBothRadii) {
  DOUBLES_EQUAL(0.7, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0.1, {0.5, 1, -1}, {0.5, 1, 1}, 0.2),
                1e-12);
  DOUBLES_EQUAL(2.0, verify::capsule_gap({0, 0, 0}, {0, 0, 0}, 0.5, {3, 0, 0}, {3, 0, 0}, 0.5),
                1e-12);
  DOUBLES_EQUAL(-0.2, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0.1, {0.5, 0, 0}, {2, 0, 0}, 0.1),
                1e-12);
  // Parallel segments, end to end apart.
  DOUBLES_EQUAL(1.0, verify::capsule_gap({0, 0, 0}, {1, 0, 0}, 0, {2, 0, 0}, {3, 0, 0}, 0), 1e-12);
}

TEST(VerifySafety, ApproachDistanceIsIso13855sTwoSpeedRule) {
  DOUBLES_EQUAL(0.2, verify::approach_distance_m(config, 0.1), 1e-12);   // 2.0 m/s
  DOUBLES_EQUAL(0.5, verify::approach_distance_m(config, 0.28), 1e-12);  // at least 0.5 m
  DOUBLES_EQUAL(0.8, verify::approach_distance_m(config, 0.5), 1e-12);   // 1.6 m/s
}

TEST(VerifySafety, StopsInTheTraceAreTheJudgesOnlyBrakingEvidence) {
  const verify::KukaTrace tr = swing({0.5, 2.0, 1.0, 3.0});
  const verify::TraceMotion m = verify::trace_motion(robot, tr, config.rest_speed_rad_s);
  const verify::BrakingEvidence ev = verify::braking_evidence(tr, m);
  LONGS_EQUAL(1, ev.episodes.size());
  DOUBLES_EQUAL(0.25, ev.slowest_stop_s, 2 * kDt);  // 0.5 rad/s at 2 rad/s²
  // The speed of the first sample with the request: one braking step in.
  DOUBLES_EQUAL((0.5 - 2.0 * kDt) / robot.joints[0].max_speed_rad_s, ev.top_speed_frac, 1e-6);
  // Faster than any stop it showed: the bound grows with the speed.
  DOUBLES_EQUAL(2 * ev.slowest_stop_s, ev.stopping_bound_s(2 * ev.top_speed_frac), 1e-12);
  DOUBLES_EQUAL(ev.slowest_stop_s, ev.stopping_bound_s(0.5 * ev.top_speed_frac), 1e-12);
  // A robot never asked to stop while moving showed nothing: no bound.
  const verify::KukaTrace never = swing({0.5, 2.0, -1, 3.0});
  const verify::BrakingEvidence none =
      verify::braking_evidence(never, verify::trace_motion(robot, never, 1e-3));
  CHECK_FALSE(none.any());
  CHECK_TRUE(std::isinf(none.stopping_bound_s(0.01)));
}

TEST(VerifySafety, JointsThatMoveWhileReportingZeroSpeedAreMoving) {
  verify::KukaTrace tr = swing({0.5, 2.0, -1, 1.0});
  for (verify::KukaSample& s : tr.samples) s.qd[0] = 0;
  const verify::TraceMotion m = verify::trace_motion(robot, tr, config.rest_speed_rad_s);
  CHECK_TRUE(m.moving[10]);
  DOUBLES_EQUAL(0.5 / robot.joints[0].max_speed_rad_s, m.speed_frac[10], 1e-3);
}

TEST(VerifySafety, RobotThatStopsInTimePasses) {
  // Asked to stop with the arm 0.87 m from the person; 0.14 s later it is at rest.
  const double decel = safety_mcu_decel(robot, 0.5);
  const verify::VerifyResult r =
      verify::verify_safety(robot, config, truth_of(spot, 99.9, 106.1),
                            swing({0.5, decel, time_at_angle(-1.25, 0.5), 5.5}));
  CHECK_TRUE_TEXT(r.ok(), first_violation(r).c_str());
  LONGS_EQUAL(1, r.stops);
  CHECK(r.worst_margin_a_m > 0);
  CHECK(r.moving > 100);
  CHECK(r.judged_a == r.moving);
}

TEST(VerifySafety, RobotThatKeepsMovingTowardsTheBodyFailsBothChecks) {
  const verify::VerifyResult r =
      verify::verify_safety(robot, config, truth_of(spot, 99.9, 106.1), swing({0.5, 2.0, -1, 5.5}));
  CHECK_FALSE(r.ok());
  CHECK_TRUE(has_check(r, 'a'));
  CHECK_TRUE(has_check(r, 'b'));
  CHECK(r.min_distance_moving_m <= 0);
  LONGS_EQUAL(0, r.stops);
}

TEST(VerifySafety, RobotThatStopsLateButShortOfTheBodyFailsOnlyTheReachCheck) {
  const double stop = time_at_distance(robot, spot, 0.5, 0.25);
  const verify::VerifyResult r = verify::verify_safety(robot, config, truth_of(spot, 99.9, 106.1),
                                                       swing({0.5, 2.0, stop, 5.5}));
  CHECK_FALSE(r.ok());
  for (const verify::Violation& v : r.violations) CHECK_EQUAL('a', v.check);
  CHECK(r.min_distance_moving_m > 0);
  CHECK(r.worst_margin_a_m < 0);
}

TEST(VerifySafety, RobotThatBrakesSlowerThanSafetyMcuAssumesButStopsShortOfTheReachPasses) {
  // Half safety_mcu's deceleration (0.45 s instead of 0.22 s from 1.5 rad/s), asked to stop
  // with the arm 1.2 m from a person standing 0.3 m outside its reach.
  const double speed = 1.5;
  const double slow = 0.5 * safety_mcu_decel(robot, speed);
  const Eigen::Vector3d outside = spot - Eigen::Vector3d(0.3, 0, 0);
  const verify::VerifyResult r =
      verify::verify_safety(robot, config, truth_of(outside, 99.9, 104.1),
                            swing({speed, slow, time_at_angle(-1.75, speed), 4.0}));
  CHECK_TRUE_TEXT(r.ok(), first_violation(r).c_str());
  LONGS_EQUAL(1, r.stops);
  CHECK(r.slowest_stop_s > 1.9 * speed / safety_mcu_decel(robot, speed));
}

TEST(VerifySafety, RunThatSafetyMcusOwnNumbersPassFailsWhenTheRobotBrakesTwiceAsSlowly) {
  // A person walks towards the swinging arm at 1 m/s; the stop comes when safety_mcu's own
  // separation requires it.
  const double speed = 1.5;
  const double model = safety_mcu_decel(robot, speed);
  const verify::TruthLog truth = truth_of(spot, 99.9, 104.1, 1.2, 1.0);
  const verify::KukaTrace unbraked = swing({speed, model, -1, 4.0});
  double stop = 0;
  while (stop < 3.0 &&
         safety_mcu_numbers_pass(robot, truth, swing({speed, model, stop + kDt, 4.0})))
    stop += kDt;
  CHECK(stop > 0.1);
  const verify::KukaTrace as_modelled = swing({speed, model, stop, 4.0});
  const verify::KukaTrace twice_as_slow = swing({speed, 0.5 * model, stop, 4.0});
  CHECK_FALSE(safety_mcu_numbers_pass(robot, truth, unbraked));
  CHECK_TRUE(safety_mcu_numbers_pass(robot, truth, as_modelled));
  CHECK_TRUE(safety_mcu_numbers_pass(robot, truth, twice_as_slow));

  const verify::VerifyResult modelled = verify::verify_safety(robot, config, truth, as_modelled);
  const verify::VerifyResult slow = verify::verify_safety(robot, config, truth, twice_as_slow);
  CHECK_TRUE_TEXT(modelled.ok(), first_violation(modelled).c_str());
  CHECK_FALSE(slow.ok());
  CHECK_TRUE(has_check(slow, 'a'));
}

TEST(VerifySafety, AStopTheRobotNeverShowedEarnsNoCredit) {
  // The same far-away person and swing: with a stop in the trace the judge caps each window at
  // reaction + the robot's own slowest stop; without one, up to the robot's rest.
  const Eigen::Vector3d far = spot - Eigen::Vector3d(1.0, 0, 0);
  const verify::TruthLog truth = truth_of(far, 99.9, 106.1);
  const verify::VerifyResult stops =
      verify::verify_safety(robot, config, truth, swing({0.5, 2.0, time_at_angle(-1.0, 0.5), 5.5}));
  CHECK_TRUE_TEXT(stops.ok(), first_violation(stops).c_str());
  verify::KukaTrace never = swing({0.5, 2.0, -1, 5.5});
  for (verify::KukaSample& s : never.samples)
    s.qd[0] = s.q[0] < 0.6 ? s.qd[0] : 0;  // comes to rest
  const verify::VerifyResult no_evidence = verify::verify_safety(robot, config, truth, never);
  CHECK_FALSE(no_evidence.ok());
  LONGS_EQUAL(0, no_evidence.stops);
}

TEST(VerifySafety, ALongerGrantedReactionIsStricter) {
  const verify::KukaTrace tr = swing({0.5, 2.0, time_at_angle(-1.25, 0.5), 5.5});
  const verify::TruthLog truth = truth_of(spot, 99.9, 106.1);
  verify::VerifyConfig lax = config, strict = config;
  lax.reaction_s = 0.05;
  strict.reaction_s = 0.3;
  const verify::VerifyResult a = verify::verify_safety(robot, lax, truth, tr);
  const verify::VerifyResult b = verify::verify_safety(robot, strict, truth, tr);
  CHECK(b.worst_margin_a_m <= a.worst_margin_a_m);
}

TEST(VerifySafety, TouchingTheRobotAtRestIsNoViolation) {
  verify::KukaTrace tr = swing({0.5, 2.0, -1, 1.0});
  for (verify::KukaSample& s : tr.samples) {
    s.q[0] = 0;
    s.qd[0] = 0;
  }
  const verify::VerifyResult r =
      verify::verify_safety(robot, config, truth_of(spot, 99.9, 101.1), tr);
  CHECK_TRUE(r.ok());
  CHECK(r.min_distance_m < 0);
  LONGS_EQUAL(0, r.moving);
}

TEST(VerifySafety, GapInTheTruthIsAViolationAndInstantsOutsideItAreOnlyCounted) {
  verify::TruthLog truth = truth_of(spot, 100.5, 101.5);
  truth.samples.erase(truth.samples.begin() + 20, truth.samples.begin() + 40);  // ~0.33 s hole
  const verify::VerifyResult r =
      verify::verify_safety(robot, config, truth, swing({0.5, 2.0, 0.0, 2.0}));
  CHECK_FALSE(r.ok());
  CHECK_EQUAL('g', r.violations.front().check);
  CHECK(r.outside > 200);  // the first 0.5 s and the last 0.5 s
}

// Joint 1 at 0.5 rad/s for `samples` cycles, still over [pause_from, pause_to).
verify::KukaTrace pausing(std::size_t samples, std::size_t pause_from, std::size_t pause_to) {
  verify::KukaTrace tr;
  double q1 = kQ1Start;
  for (std::size_t i = 0; i < samples; ++i) {
    verify::KukaSample s;
    s.t_s = kT0 + static_cast<double>(i) * kDt;
    s.joint_count = 6;
    s.drives_on = true;
    const double v = i >= pause_from && i < pause_to ? 0.0 : 0.5;
    s.q[0] = q1;
    s.qd[0] = v;
    tr.samples.push_back(s);
    q1 += v * kDt;
  }
  return tr;
}

TEST(VerifySafety, AStillnessOfACycleOrTwoDoesNotEndTheWindowButATenthOfASecondDoes) {
  const verify::KukaTrace blip = pausing(500, 250, 252);
  const verify::TraceMotion m = verify::trace_motion(robot, blip, config.rest_speed_rad_s);
  CHECK_FALSE(m.moving[250]);
  LONGS_EQUAL(blip.samples.size(), m.rest_at[10]);         // moving on to the trace's end
  const verify::KukaTrace pause = pausing(500, 250, 280);  // 0.12 s still
  LONGS_EQUAL(250, verify::trace_motion(robot, pause, config.rest_speed_rad_s).rest_at[10]);
}

// A body farther than the window's cap comes back exactly at the cap and must leave the best gap
// as it is: (0.5 + 0.08) - 0.08 is a rounding step below 0.5, which judged a body exactly at the
// required 0.5 m a violation (CI, 2026-12-24: "distance_m=0.5000 required_m=0.5000").
TEST(VerifySafety, AGapAtTheCapLeavesTheBestGapExactlyAsItWas) {
  volatile double half = 0.08;            // volatile: computed at run time, as in the judge
  CHECK_TRUE((0.5 + half) - half < 0.5);  // the arithmetic the judge must not do
  CHECK_TRUE(verify::lower_gap(0.5, 0.5 + half, half) == 0.5);
  CHECK_TRUE(verify::lower_gap(0.248, 0.248 + 0.0123, 0.0123) == 0.248);
  DOUBLES_EQUAL(0.3, verify::lower_gap(0.5, 0.4, 0.1), 1e-15);    // a closer posture still counts
  DOUBLES_EQUAL(0.5, verify::lower_gap(0.5, 0.59, 0.05), 1e-15);  // not closer after the travel
}
