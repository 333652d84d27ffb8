// Property: kuka_sim's true stopping trajectory, with brakes 20 % weaker than its own data
// file says, stays inside safety_mcu's worst-case roll-out (the swept volume's joint-space
// intervals) at every sampled instant, for random postures, joint speeds, override, stop
// instants and stop categories. The two sides share no braking assumption: kuka_sim brakes
// path-synchronously from sim/kuka_sim/data, safety_mcu bounds it from the robot file and its
// ISO 10218-1 Annex B stopping data.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "hybridcell/safety/robot_model.hpp"
#include "hybridcell/safety/rollout.hpp"
#include "hybridcell/sim/controller_model.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using safety::JointVector;

namespace {

constexpr unsigned kSeed = 1919;
constexpr int kScenes = 1000;
constexpr double kWear = 0.8;     // deceleration x 0.8, braking time / 0.8
constexpr double kCycle = 0.002;  // sim cycle: divides the reaction time below exactly

safety::RobotModel shipped_robot() {
  safety::RobotModel m;
  std::string error;
  if (!safety::load_robot_model(HC_SOURCE_DIR "/config/robots/kr6r900sixx.robot", &m, &error)) {
    FAIL(error.c_str());
  }
  return m;
}

safety::StopCommand command(std::uint16_t hb, int category, std::uint8_t override_pct) {
  safety::StopCommand c;
  c.safety_stop_1 = category == 1;
  c.safety_stop_2 = category != 0;
  c.override_pct = override_pct;
  c.heartbeat = hb;
  return c;
}

struct Outcome {
  bool inside = true;
  double worst_excess_rad = 0;  // largest distance outside an interval's pad
  std::size_t worst_joint = 0;
};

// Interval of roll-out `r` that covers time t (s after the measured state); the last one after
// the horizon, where the robot must stand inside it.
const safety::RolloutInterval& interval_at(const safety::Rollout& r, double t) {
  const double x = t / r.horizon_s * static_cast<double>(r.interval_count);
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(std::max(x, 0.0)),
                                       r.interval_count - 1);
  return r.intervals[k];
}

void check_inside(const safety::RobotModel& m, const safety::Rollout& r, double t,
                  const hw::JointArray& q, Outcome* o) {
  const safety::RolloutInterval& iv = interval_at(r, t);
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    // Worst-case intervals are boxes around one posture (from == to).
    const double excess = std::abs(q[j] - r.postures[iv.from][j]) - iv.pad_rad[j];
    if (excess > 1e-9) {
      o->inside = false;
      if (excess > o->worst_excess_rad) {
        o->worst_excess_rad = excess;
        o->worst_joint = j;
      }
    }
  }
}

}  // namespace

TEST_GROUP(BrakingProperty){};

TEST(BrakingProperty, TrueStoppingTrajectoryStaysInsideTheSweptVolume) {
  std::printf("\n[BrakingProperty] seed %u, %d scenes, brake wear %.2f\n", kSeed, kScenes, kWear);
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0, 1);
  const safety::RobotModel m = shipped_robot();
  safety::RolloutConfig rc;  // extra_reaction_s: safety_mcu's share of the reaction time
  const double tr = m.reaction_time_s + rc.extra_reaction_s;
  const int reaction_cycles = static_cast<int>(std::lround(tr / kCycle));
  int outside = 0, stopped = 0;
  Outcome worst;
  for (int scene = 0; scene < kScenes; ++scene) {
    sim::ControllerConfig cc;
    cc.cycle_s = kCycle;
    cc.brake_wear = kWear;
    cc.has_initial_q = true;
    hw::MotionJob job;
    job.id = 1;
    job.joint_count = static_cast<std::uint8_t>(m.joint_count);
    hw::Waypoint w;
    // A straight joint-space move across most of the range: each joint's share of it (and so
    // its speed) random, one or two joints often nearly still beside a fast one.
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      const safety::JointModel& jm = m.joints[j];
      const double mid = 0.5 * (jm.min_rad + jm.max_rad), half = 0.5 * (jm.max_rad - jm.min_rad);
      const double share = u(rng) < 0.3 ? 0.05 * u(rng) : u(rng);
      const double from = mid - 0.8 * half * (u(rng) < 0.5 ? 1 : -1) * share;
      cc.initial_q_rad[j] = from;
      w.q[j] = std::clamp(2 * mid - from, jm.min_rad, jm.max_rad);
    }
    w.speed = 0.3 + 0.7 * u(rng);
    job.points.push_back(w);
    sim::ControllerModel ctl(m, cc);
    CHECK(ctl.submit(job).state == hw::JobState::kQueued);
    const auto override_pct = static_cast<std::uint8_t>(40 + 60 * u(rng));
    const int category = u(rng) < 0.5 ? 1 : 2;
    const double stop_at = 0.05 + 0.9 * u(rng);  // while ramping up or cruising
    double t = 0;
    std::uint16_t hb = 0;
    const auto cycle = [&](int cat, std::uint8_t ov) {
      t += kCycle;
      ctl.on_command(command(++hb, cat, ov), t);
      ctl.step(t);
    };
    while (t < stop_at) cycle(0, override_pct);
    if (ctl.job_status().state != hw::JobState::kRunning) continue;  // arrived already
    // safety_mcu's view at the stop instant: the measured state, rolled out.
    const hw::ControllerReport at_stop = ctl.report();
    safety::RobotState s;
    s.joint_count = static_cast<std::uint8_t>(m.joint_count);
    s.q = at_stop.robot.q;
    s.qd = at_stop.robot.qd;
    safety::Rollout r;
    safety::compute_rollout(m, rc, s, safety::PlanInput{}, 0, &r);
    // The stop reaches the controller after the whole reaction time, while the operator turns
    // the override up to 100 % (the roll-out allows full acceleration meanwhile); then the
    // controller brakes along its path until it stands.
    Outcome o;
    const double t0 = t;
    for (int i = 0; i < reaction_cycles; ++i) {
      cycle(0, 100);
      check_inside(m, r, t - t0, ctl.report().robot.q, &o);
    }
    bool standing = false;
    for (int i = 0; i < 1000 && !standing; ++i) {
      cycle(category, 100);
      check_inside(m, r, t - t0, ctl.report().robot.q, &o);
      standing = ctl.stop_state() == safety::StopState::kStop2Holding ||
                 ctl.stop_state() == safety::StopState::kStop1Off;
    }
    if (standing) ++stopped;
    CHECK_TRUE(standing);
    if (!o.inside) {
      ++outside;
      if (o.worst_excess_rad > worst.worst_excess_rad) worst = o;
    }
  }
  std::printf(
      "[BrakingProperty] %d stops, %d outside the swept volume, worst %.2f deg outside on A%zu\n",
      stopped, outside, worst.worst_excess_rad * 180 / 3.141592653589793, worst.worst_joint + 1);
  CHECK_TRUE(stopped > kScenes / 2);  // the property is exercised
  LONGS_EQUAL(0, outside);
}
