#include <atomic>
#include <chrono>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

#include "hybridcell/hw/skeleton_udp.hpp"
#include "hybridcell/tracking/live_tracker.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

tracking::LiveTrackerConfig loopback() {
  tracking::LiveTrackerConfig c;
  c.listen_address = "127.0.0.1";
  c.listen_port = 0;
  c.max_publish_period_s = 0.02;
  return c;
}

tracking::Calibration shipped_calibration() {
  return tracking::load_calibration(std::string(HC_SOURCE_DIR) + "/config/tracking/sensors.json");
}

void wait_until(const std::function<bool()>& done) {
  for (int i = 0; i < 200 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

}  // namespace

TEST_GROUP(LiveTracker){};

TEST(LiveTracker, KeepsPublishingWithoutInputSoSafetyMcuHearsNoHuman) {
  std::atomic<int> published{0};
  std::atomic<int> humans{-1};
  tracking::LiveTracker t(shipped_calibration(), loopback(), [&](const protocol::HumanSpheres& s, std::uint64_t) {
    humans = s.human_count;
    ++published;
  });
  t.start();
  CHECK(t.local_port() != 0);
  wait_until([&] { return published >= 5; });
  t.stop();
  CHECK(published >= 5);
  LONGS_EQUAL(0, humans.load());
}

TEST(LiveTracker, CountsFramesAndRefusesGarbageWithoutStopping) {
  tracking::LiveTracker t(shipped_calibration(), loopback(), {});
  t.start();
  hw::SkeletonUdpSender tx;
  CHECK(tx.open("127.0.0.1", t.local_port()) == hw::StreamStatus::kOk);
  CHECK(tx.send_raw("{\"not\": \"a skeleton frame\"") == hw::StreamStatus::kOk);
  hw::SkeletonFrame f;
  f.sensor_id = 1;
  f.frame_seq = 1;
  f.capture_time_us = tracking::monotonic_us();
  CHECK(tx.send(f) == hw::StreamStatus::kOk);
  wait_until([&] { return t.counters().frames >= 1 && t.counters().bad_datagrams >= 1; });
  const auto c = t.counters();
  t.stop();
  LONGS_EQUAL(1, c.frames);
  LONGS_EQUAL(1, c.bad_datagrams);
  CHECK(c.published >= 1);
}

TEST(LiveTracker, NamesTheAddressWhenItCannotListen) {
  tracking::LiveTrackerConfig c = loopback();
  c.listen_address = "300.1.2.3";
  tracking::LiveTracker t(shipped_calibration(), c, {});
  try {
    t.start();
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    STRCMP_CONTAINS("300.1.2.3", e.what());
  }
}
