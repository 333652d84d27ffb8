// The running calibration check inside the live tracking loop planner_host runs (LiveTracker with
// calibration_check on, as shipped): the benchmark cell's frames are sent over loopback UDP in
// real time, sensor 2 is shifted by 10 cm 4 s in, and the loop must report it on its check
// thread, stop fusing its frames, and keep publishing spheres. About 10 s of wall time.
#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "fusion_fixtures.hpp"
#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/live_tracker.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;

TEST_GROUP(LiveKnockCheck){};

TEST(LiveKnockCheck, ALiveTrackerReportsAKnockedSensorOnItsCheckThreadAndStopsFusingIt) {
  constexpr double kKnockS = 4.0;
  constexpr double kSeconds = 11.0;
  humans::Scene scene =
      benchmark_scene(4, 42, test::clip("01_01.bvh"), test::clip("Boxing_Toes.bvh"));
  scene.sensor(1).add_fault({humans::FaultKind::kShifted, kKnockS, 1e9, 0.10});
  EvalConfig eval;
  eval.seed = 42;
  LiveTrackerConfig config;
  config.listen_address = "127.0.0.1";
  config.max_publish_period_s = 0.05;
  std::mutex mutex;
  std::vector<KnockReport> reports;
  std::atomic<int> published{0};
  LiveTrackerHooks hooks;
  hooks.on_knock = [&](const KnockReport& r, std::uint64_t) {
    std::lock_guard<std::mutex> lock(mutex);
    reports.push_back(r);
  };
  LiveTracker tracker(
      nominal_calibration(scene, eval), config,
      [&](const protocol::HumanSpheres&, std::uint64_t) { ++published; }, hooks);
  tracker.start();
  hw::SkeletonUdpSender tx;
  CHECK(tx.open("127.0.0.1", tracker.local_port()) == hw::StreamStatus::kOk);

  // Scene time 0 is now; every frame goes out at its arrival time with its capture time moved
  // by the same offset, so the tracker sees the scene's latencies on the host clock.
  const std::uint64_t base_us = monotonic_us() + 100000;
  const auto start = std::chrono::steady_clock::now() + std::chrono::milliseconds(100);
  for (humans::Delivery d : scene.run(kSeconds)) {
    std::this_thread::sleep_until(start + std::chrono::microseconds(test::us(d.arrival_s)));
    d.frame.capture_time_us += base_us;
    CHECK(tx.send(d.frame) == hw::StreamStatus::kOk);
  }
  const LiveTrackerCounters c = tracker.counters();
  const int published_at_end = published.load();
  tracker.stop();

  std::printf("\n%zu report(s), %llu of %llu frames excluded, %d publications\n", reports.size(),
              static_cast<unsigned long long>(c.excluded),
              static_cast<unsigned long long>(c.frames), published_at_end);
  LONGS_EQUAL(1, reports.size());
  LONGS_EQUAL(2, reports[0].sensor_id);
  CHECK(reports[0].excluded);
  LONGS_EQUAL(1, c.knocked_sensors);
  CHECK(c.excluded > 0);
  CHECK(c.refused >= c.excluded);
  // 11 s at >= 20 Hz: the spheres keep going out while the sensor is excluded.
  CHECK(published_at_end >= 200);
}
