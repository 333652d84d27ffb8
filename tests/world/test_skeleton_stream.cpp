// The skeleton sensors and the ground truth as sim_world runs them: frames reach a real UDP
// receiver (the tracking input's decoder), and the truth log parses and matches the body.
#include <cstdio>
#include <string>

#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/verify/truth_log.hpp"
#include "hybridcell/world/reactive_worker.hpp"
#include "hybridcell/world/skeleton_stream.hpp"
#include "world_fixture.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::world;

TEST_GROUP(SkeletonStream){};

TEST(SkeletonStream, SendsFramesTheTrackingReceiverAcceptsAndWritesTheTrueBody) {
  hw::SkeletonUdpReceiver rx;
  CHECK(rx.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  hw::SkeletonUdpSender tx;
  CHECK(tx.open("127.0.0.1", rx.local_port()) == hw::StreamStatus::kOk);
  std::FILE* truth = std::tmpfile();
  const double t0 = 1000.0;  // the stream runs on the caller's clock: simulated here
  ReactiveWorker worker({0.2, -0.6}, 0.0, t0);
  humans::Action walk;
  walk.kind = humans::ActionKind::kWalk;
  walk.target = Eigen::Vector3d(-0.5, 0.3, 0);
  (void)worker.append({walk}, t0);
  SkeletonStream stream(kinect_configs(test::shipped_config(), t0, 5), &worker, &tx, truth);
  int received = 0, with_body = 0;
  double worst_head_error = 0;
  for (int k = 0; k <= 200; ++k) {  // 2 s in 10 ms steps
    stream.poll(t0 + 0.01 * k);
    hw::SkeletonFrame f;
    while (rx.poll(&f) == hw::StreamStatus::kOk) {
      ++received;
      if (f.body_count == 0) continue;
      ++with_body;
      const double t = static_cast<double>(f.capture_time_us) * 1e-6;
      const Eigen::Vector3d head = worker.pose_at(t)[hw::index(hw::Joint::kHead)];
      const Eigen::Isometry3d& pose = test::shipped_config().skeleton_sensors[f.sensor_id - 1].cell_from_sensor;
      const auto& j = f.bodies[0].joints[hw::index(hw::Joint::kHead)];
      if (j.state == hw::JointState::kNotTracked) continue;  // out of this sensor's view
      const Eigen::Vector3d seen = pose * Eigen::Vector3d(j.position_m[0], j.position_m[1], j.position_m[2]);
      worst_head_error = std::max(worst_head_error, (seen - head).norm());
    }
  }
  LONGS_EQUAL(0, rx.bad_frames());
  CHECK(stream.stats().captured >= 4 * 55);  // (at least) four sensors at 30 Hz for ~2 s
  CHECK(received >= static_cast<int>(stream.stats().sent) - 2);
  CHECK(with_body > received / 2);
  CHECK(worst_head_error < 0.25);  // sensor noise and outliers, never a different place

  std::rewind(truth);
  std::string text;
  char buf[8192];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, truth)) > 0;) text.append(buf, n);
  std::fclose(truth);
  verify::TruthLog log;
  std::string error;
  CHECK_TRUE_TEXT(verify::parse_truth_log(text, &log, &error), error.c_str());
  LONGS_EQUAL(stream.stats().truth_lines, log.samples.size());
  for (const verify::TruthSample& s : log.samples) {
    const verify::BodyCapsules truth_body = verify::body_capsules(worker.pose_at(s.t_s));
    LONGS_EQUAL(truth_body.size(), s.capsules.size());
    for (std::size_t i = 0; i < truth_body.size(); ++i) {
      CHECK((truth_body[i].a - s.capsules[i].a).norm() < 1e-3);
      CHECK((truth_body[i].b - s.capsules[i].b).norm() < 1e-3);
    }
  }
}

TEST(SkeletonStream, ARoutedSensorsFramesGoToItsOwnReceiverAndOnlyThere) {
  // sim_world --sensor-to: one sensor PC per Kinect (docs/distributed.md).
  hw::SkeletonUdpReceiver rest_rx, two_rx;
  CHECK(rest_rx.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  CHECK(two_rx.open("127.0.0.1", 0) == hw::StreamStatus::kOk);
  hw::SkeletonUdpSender rest_tx, two_tx;
  CHECK(rest_tx.open("127.0.0.1", rest_rx.local_port()) == hw::StreamStatus::kOk);
  CHECK(two_tx.open("127.0.0.1", two_rx.local_port()) == hw::StreamStatus::kOk);
  const double t0 = 1000.0;
  ReactiveWorker worker({0.2, -0.6}, 0.0, t0);
  SkeletonStream stream(kinect_configs(test::shipped_config(), t0, 5), &worker, &rest_tx, nullptr);
  CHECK(stream.route(2, &two_tx));
  int to_two = 0, to_rest = 0;
  for (int k = 0; k <= 100; ++k) {  // 1 s
    stream.poll(t0 + 0.01 * k);
    hw::SkeletonFrame f;
    while (two_rx.poll(&f) == hw::StreamStatus::kOk) {
      LONGS_EQUAL(2, f.sensor_id);
      ++to_two;
    }
    while (rest_rx.poll(&f) == hw::StreamStatus::kOk) {
      CHECK(f.sensor_id != 2);
      ++to_rest;
    }
  }
  CHECK(to_two >= 20);           // 30 Hz for ~1 s, minus latency and drops
  CHECK(to_rest >= 3 * to_two);  // the other sensors, at least three of them
}

TEST(SkeletonStream, RefusesARouteBeyondItsCapacity) {
  hw::SkeletonUdpSender tx;
  CHECK(tx.open("127.0.0.1", 9) == hw::StreamStatus::kOk);
  const double t0 = 1000.0;
  ReactiveWorker worker({0.2, -0.6}, 0.0, t0);
  SkeletonStream stream(kinect_configs(test::shipped_config(), t0, 5), &worker, &tx, nullptr);
  for (std::uint16_t id = 1; id <= SkeletonStream::kMaxRoutes; ++id) CHECK(stream.route(id, &tx));
  CHECK_FALSE(stream.route(99, &tx));
}
