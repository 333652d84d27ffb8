// The fused spheres on DDS for viewers (dds_spheres_output.hpp): what planner_host writes on
// rt/hybridcell/humans/spheres is what a subscriber of the ROS 2-named topic reads, field by field,
// with a real Cyclone reader on a domain of this process's own (1 + pid % 100).
#include <unistd.h>

#include <chrono>
#include <thread>

#include "hybridcell/dds/spheres_topic.hpp"
#include "hybridcell/dds_input/dds_spheres_output.hpp"
#include "hybridcell/protocol/clock.hpp"

// Last: CppUTest's leak-detector macros redefine new.
#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

protocol::HumanSpheres two_people() {
  protocol::HumanSpheres s;
  s.capture_time_us = 12'345'678'901ULL;
  s.human_count = 2;
  s.tracking_uncertainty_mm = 42;
  for (std::uint8_t h = 0; h < 2; ++h) {
    protocol::Human& p = s.humans[h];
    p.id = static_cast<std::uint16_t>(7 + h);
    p.state = h == 0 ? protocol::TrackingState::kTracked : protocol::TrackingState::kOccluded;
    p.sphere_count = h == 0 ? 22 : 3;
    for (std::uint8_t k = 0; k < p.sphere_count; ++k)
      p.spheres[k] = {0.1F * k, -0.2F * h, 1.0F, 0.05F + 0.01F * k,
                      static_cast<std::uint8_t>(255 - k)};
  }
  return s;
}

}  // namespace

TEST_GROUP(DdsSpheres){};

TEST(DdsSpheres, AViewerReadsEverySphereTheHostWroteWithItsStampStateAndUncertainty) {
  const auto domain = static_cast<std::uint32_t>(1 + getpid() % 100);
  dds_input::DdsSpheresOutput out(domain);
  dds::Participant viewer(domain);
  const dds_entity_t topic = dds::create_spheres_topic(viewer.handle());
  const dds_entity_t reader = dds::create_spheres_reader(viewer.handle(), topic);
  const protocol::HumanSpheres sent = two_people();

  // Best-effort: samples written before discovery matched the reader are gone, so write every
  // 20 ms (as the tracker does at 50 Hz) until one is read, for at most 5 s.
  void* samples[1] = {nullptr};
  dds_sample_info_t info[1];
  dds_return_t n = 0;
  for (int i = 0; i < 250 && n <= 0; ++i) {
    CHECK(out.publish(sent));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    n = dds_take(reader, samples, info, 1, 1);
  }
  LONGS_EQUAL(1, n);
  CHECK(info[0].valid_data);
  const auto& got = *static_cast<const dds::SpheresSample*>(samples[0]);
  LONGS_EQUAL(12345, got.header.stamp.sec);
  LONGS_EQUAL(678'901'000, got.header.stamp.nanosec);
  STRCMP_EQUAL("cell", got.header.frame_id);
  DOUBLES_EQUAL(0.042, got.tracking_uncertainty, 1e-6);
  LONGS_EQUAL(2, got.humans._length);
  for (std::size_t h = 0; h < 2; ++h) {
    const protocol::Human& p = sent.humans[h];
    const auto& g = got.humans._buffer[h];
    LONGS_EQUAL(p.id, g.id);
    LONGS_EQUAL(static_cast<int>(p.state), g.state);
    LONGS_EQUAL(p.sphere_count, g.spheres._length);
    for (std::size_t k = 0; k < p.sphere_count; ++k) {
      DOUBLES_EQUAL(p.spheres[k].x, g.spheres._buffer[k].center.x, 1e-6);
      DOUBLES_EQUAL(p.spheres[k].y, g.spheres._buffer[k].center.y, 1e-6);
      DOUBLES_EQUAL(p.spheres[k].radius, g.spheres._buffer[k].radius, 1e-6);
      DOUBLES_EQUAL(p.spheres[k].quality / 255.0, g.spheres._buffer[k].quality, 1e-6);
    }
  }
  CHECK(dds_return_loan(reader, samples, n) == DDS_RETCODE_OK);
  LONGS_EQUAL(0, out.failed_writes());
  CHECK(out.written() >= 1);
}
