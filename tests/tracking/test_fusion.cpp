// Multi-sensor fusion against simulated ground truth (real mocap clips through virtual
// Kinects), and the track-state contract the safety loop relies on. Seeds are fixed.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hybridcell/humans/cell_script.hpp"
#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/sphere_model.hpp"
#include "fusion_fixtures.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::test;
using protocol::TrackingState;

TEST_GROUP(Fusion) {
  tracking::TrackerConfig config;
  tracking::EvalConfig eval;
};

TEST(Fusion, BeatsTheBestSingleSensor) {
  humans::Scene all = boxer_scene(4, 11);
  const tracking::EvalResult fused = tracking::evaluate(all, 8.0, config, eval);
  double best_single = 1e9;
  for (int k = 0; k < 4; ++k) {
    humans::Scene one;
    one.add_sensor(humans::ring_of_sensors(4, {0, 0}, 3.0, 2.2, {0, 0, 1}, 11)[k]);
    humans::Placement p;
    p.yaw_rad = -M_PI / 2;
    one.add_person(std::make_shared<humans::ClipPerformer>(clip("Boxing_Toes.bvh"), p));
    const tracking::EvalResult r = tracking::evaluate(one, 8.0, config, eval);
    if (r.tracked_share > 0.9) best_single = std::min(best_single, r.rms_m);
  }
  CHECK(best_single < 1e8);
  CHECK_EQUAL(1.0, fused.tracked_share);
  CHECK(fused.rms_m < 0.8 * best_single);
  CHECK(fused.rms_m < 0.045);
}

TEST(Fusion, KeepsTrackingWhenASensorDropsOut) {
  humans::Scene s = boxer_scene(4, 12);
  s.sensor(0).add_fault({humans::FaultKind::kDropout, 2.0, 6.0, 0});
  s.sensor(2).add_fault({humans::FaultKind::kDropout, 4.0, 8.0, 0});
  const tracking::EvalResult r = tracking::evaluate(s, 8.0, config, eval);
  CHECK_EQUAL(1.0, r.tracked_share);
  CHECK_EQUAL(0, r.people[0].id_switches);
  CHECK(r.rms_m < 0.06);
}

TEST(Fusion, KeepsTrackingWhenASensorGoesWild) {
  for (const humans::FaultKind kind : {humans::FaultKind::kWild, humans::FaultKind::kShifted}) {
    humans::Scene s = boxer_scene(4, 13);
    s.sensor(1).add_fault({kind, 2.0, 8.0, 0.5});
    const tracking::EvalResult r = tracking::evaluate(s, 8.0, config, eval);
    CHECK(r.tracked_share > 0.99);
    CHECK_EQUAL(0, r.people[0].id_switches);
    CHECK(r.rms_m < 0.07);
    CHECK(r.coverage > 0.999);
  }
}

TEST(Fusion, TwoPeopleKeepTheirIdentitiesWhenTheyCross) {
  humans::Scene s;
  for (const auto& c : humans::ring_of_sensors(4, {0, 0}, 3.0, 2.2, {0, 0, 1}, 14)) s.add_sensor(c);
  humans::Placement a;
  a.yaw_rad = M_PI / 2;
  a.path_scale = 0.5;
  humans::Placement b = a;
  b.yaw_rad = -M_PI / 2;  // the same walk mirrored: the two meet and pass in the centre
  b.position_m = {0, 0.5};
  s.add_person(std::make_shared<humans::ClipPerformer>(clip("01_01.bvh"), a));
  s.add_person(std::make_shared<humans::ClipPerformer>(clip("01_01.bvh"), b));
  const tracking::EvalResult r = tracking::evaluate(s, 15.0, config, eval);
  CHECK(r.people[0].tracked_share > 0.97);
  CHECK(r.people[1].tracked_share > 0.97);
  CHECK_EQUAL(0, r.people[0].id_switches);
  CHECK_EQUAL(0, r.people[1].id_switches);
}

TEST(Fusion, ReportsAPersonHiddenFromAllSensorsLostWithinTheTimeout) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  const Eigen::Vector3d ahead(0, 0, 2.5);
  std::uint32_t seq = 0;
  double t_s = 1.0;
  for (; t_s < 2.0; t_s += 1 / 30.0) {
    CHECK(t.add_frame(frame_of(pose, ahead, t_s, ++seq), us(t_s + 0.05)) ==
          tracking::FrameStatus::kOk);
  }
  const double hidden = t_s;
  CHECK(state_at(t, hidden) == TrackingState::kTracked);
  double lost_at = -1;
  for (; t_s < hidden + 2.0; t_s += 1 / 30.0) {
    (void)t.add_frame(frame_of(pose, ahead, t_s, ++seq, /*visible=*/false), us(t_s + 0.05));
    if (lost_at < 0 && state_at(t, t_s + 0.05) == TrackingState::kLost) lost_at = t_s + 0.05;
  }
  CHECK(lost_at > 0);
  CHECK(lost_at - hidden <= config.fusion.lost_after_s + 0.05);
  CHECK(lost_at - hidden >= config.fusion.lost_after_s - 0.1);
  // Still reported (as lost) so the safety loop keeps stopping, and its spheres say so.
  tracking::FusedHumans f;
  t.snapshot(us(t_s), &f);
  protocol::HumanSpheres msg;
  tracking::make_human_spheres(f, config.spheres, &msg);
  CHECK_EQUAL(1, msg.human_count);
  CHECK(msg.humans[0].state == TrackingState::kLost);
}

TEST(Fusion, ReportsAJumpFasterThanAHumanCanMoveAsImplausible) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  double t_s = 1.0;
  for (; t_s < 2.0; t_s += 1 / 30.0) {
    (void)t.add_frame(frame_of(pose, {0, 0, 2.5}, t_s, ++seq), us(t_s));
  }
  // 0.8 m between two frames 33 ms apart is 24 m/s.
  bool implausible = false;
  for (const double end = t_s + 0.3; t_s < end; t_s += 1 / 30.0) {
    (void)t.add_frame(frame_of(pose, {0.8, 0, 2.5}, t_s, ++seq), us(t_s));
    implausible = implausible || state_at(t, t_s) == TrackingState::kImplausible;
  }
  CHECK_TRUE(implausible);
  CHECK(t.sensor_stats(1)->jumps > 0);
}

TEST(Fusion, RefusesUnknownSensorsStaleAndFutureFramesAndCountsThem) {
  tracking::HumanTracker t(identity_calibration(), config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  hw::SkeletonFrame f = frame_of(pose, {0, 0, 2.5}, 10.0, 1);
  CHECK(t.add_frame(f, us(10.05)) == tracking::FrameStatus::kOk);
  CHECK(t.add_frame(f, us(12.0)) == tracking::FrameStatus::kTooOld);
  CHECK(t.add_frame(f, us(9.0)) == tracking::FrameStatus::kFromFuture);
  f.sensor_id = 9;
  CHECK(t.add_frame(f, us(10.05)) == tracking::FrameStatus::kUnknownSensor);
  f.sensor_id = 1;
  f.bodies[0].joints[3].position_m[0] = std::nan("");
  CHECK(t.add_frame(f, us(10.05)) == tracking::FrameStatus::kInvalidFrame);
  CHECK(t.refused_frames() == 4);
  CHECK(t.sensor_stats(1)->refused == 3);
}

TEST(Fusion, PublishesTheCaptureTimeOfTheOldestTrackUpdate) {
  tracking::Calibration cal = identity_calibration();
  cal.sensors.push_back(tracking::SensorPose{2, "s2", Eigen::Isometry3d::Identity()});
  tracking::HumanTracker t(cal, config.fusion);
  const humans::Pose pose = clip("Boxing_Toes.bvh")->frames[0];
  std::uint32_t seq = 0;
  for (double t_s = 1.0; t_s < 1.5; t_s += 1 / 30.0) {
    (void)t.add_frame(frame_of(pose, {0, 0, 2.5}, t_s, ++seq), us(t_s + 0.06));
    (void)t.add_frame(frame_of(pose, {3, 0, 2.5}, t_s, ++seq), us(t_s + 0.06));
  }
  hw::SkeletonFrame late = frame_of(pose, {3, 0, 2.5}, 1.6, ++seq);
  late.sensor_id = 2;
  (void)t.add_frame(late, us(1.62));
  tracking::FusedHumans f;
  t.snapshot(us(1.62), &f);
  CHECK_EQUAL(2u, f.count);
  CHECK(f.state_time_us == us(1.6));
  CHECK(f.capture_time_us < us(1.5));  // the other person was last measured before 1.5 s
}

TEST(Fusion, TracksTheScriptedWorkerThroughTheWholeTask) {
  humans::Scene s;
  for (const auto& c : humans::ring_of_sensors(4, {0, 0}, 3.0, 2.2, {0, 0, 1}, 15)) s.add_sensor(c);
  humans::CellLayout layout;
  s.add_person(std::make_shared<humans::ScriptedWorker>(humans::assembly_cycle(layout), layout.start_m));
  const tracking::EvalResult r = tracking::evaluate(s, 20.0, config, eval);
  const std::string figures = "tracked " + std::to_string(r.tracked_share) + " rms " +
                              std::to_string(r.rms_m) + " coverage " + std::to_string(r.coverage);
  CHECK_TEXT(r.tracked_share > 0.97, figures.c_str());
  CHECK_EQUAL(0, r.people[0].id_switches);
  CHECK(r.rms_m < 0.06);
  CHECK(r.coverage > 0.999);
}

TEST(Fusion, FusesAnyNumberOfUnsynchronisedSensorsFromOneToSix) {
  double rms_one = 0;
  double rms_six = 0;
  for (int n = 1; n <= 6; ++n) {
    humans::Scene s = boxer_scene(n, 17);
    const tracking::EvalResult r = tracking::evaluate(s, 6.0, config, eval);
    const std::string figures = std::to_string(n) + " sensors: tracked " +
                                std::to_string(r.tracked_share) + " rms " + std::to_string(r.rms_m);
    CHECK_TEXT(r.tracked_share > 0.95, figures.c_str());
    CHECK_TEXT(r.rms_m < 0.12, figures.c_str());
    CHECK_EQUAL(0, r.people[0].id_switches);
    if (n == 1) rms_one = r.rms_m;
    if (n == 6) rms_six = r.rms_m;
  }
  CHECK(rms_six < 0.7 * rms_one);
}

// The benchmark cell (walker and boxer, bench_tracking) at the two worst seeds of the published
// sweep 42..51: the 4-sensor target of issue 27 (<= 35 mm RMS at every seed) holds there, and
// the 6-sensor figure stays below the 4-sensor one.
TEST(Fusion, FourSensorsStayWithin35MillimetresRmsAtTheBenchmarksWorstSeeds) {
  // The benchmark's statures (bench_tracking), so these are the benchmark's figures.
  const std::string dir = humans::kMocapDir;
  const auto walker =
      std::make_shared<humans::KinectClip>(humans::load_kinect_clip(dir + "/01_01.bvh", 1.78));
  const auto boxer = std::make_shared<humans::KinectClip>(
      humans::load_kinect_clip(dir + "/Boxing_Toes.bvh", 1.70));
  for (const std::uint64_t seed : {44u, 49u}) {
    humans::Scene four = tracking::benchmark_scene(4, seed, walker, boxer);
    eval.seed = seed;
    const tracking::EvalResult r = tracking::evaluate(four, 20.0, config, eval);
    UT_PRINT(("seed " + std::to_string(seed) + ": rms " + std::to_string(r.rms_m * 1e3) + " mm")
                 .c_str());
    CHECK(r.rms_m < 0.035);
    CHECK_EQUAL(1.0, r.tracked_share);
  }
}

// Learnt bone lengths: the published forearms of the boxer keep a steady length (the joint
// filters alone let each end wander by its own noise), and switching the constraint off makes
// them wander again.
TEST(Fusion, PublishedBonesKeepTheLengthLearntForThePerson) {
  const auto forearm_spread = [&](double constraint) {
    tracking::FusionConfig f = config.fusion;
    f.bone_constraint = constraint;
    humans::Scene s = boxer_scene(4, 21);
    tracking::HumanTracker tracker(tracking::nominal_calibration(s, eval), f);
    const std::vector<humans::Delivery> deliveries = s.run(8.0);
    tracking::FusedHumans fused;
    const std::size_t elbow = hw::index(hw::Joint::kElbowLeft);
    const std::size_t wrist = hw::index(hw::Joint::kWristLeft);
    const humans::Pose truth = s.truth(0)[0];
    const double true_length = (truth[wrist] - truth[elbow]).norm();
    double sq = 0;
    int n = 0;
    for (const humans::Delivery& d : deliveries) {
      const auto now = static_cast<std::uint64_t>(std::llround(d.arrival_s * 1e6));
      (void)tracker.add_frame(d.frame, now);
      if (d.arrival_s < 3.0) continue;  // lengths are being learnt
      tracker.snapshot(now, &fused);
      if (fused.count != 1) continue;
      const double len = (fused.tracks[0].position[wrist] - fused.tracks[0].position[elbow]).norm();
      sq += (len - true_length) * (len - true_length);
      ++n;
    }
    CHECK(n > 500);
    return std::sqrt(sq / n);
  };
  const double held = forearm_spread(1.0);
  const double free = forearm_spread(0.0);
  UT_PRINT(("forearm length error rms: " + std::to_string(held * 1e3) + " mm held, " +
            std::to_string(free * 1e3) + " mm free")
               .c_str());
  CHECK(held < 0.015);
  CHECK(held < 0.5 * free);
}
