// The per-frame path (add_frame, snapshot, sphere model) allocates nothing: CppUTest's
// new/delete overloads are active in this suite and route through a counting allocator.
#include <memory>
#include <vector>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/sphere_model.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

#include "counting_test_allocator.hpp"

using namespace hybridcell;

namespace {

std::uint64_t us(double s) { return static_cast<std::uint64_t>(s * 1e6); }

}  // namespace

TEST_GROUP(FusionAllocation){};

TEST(FusionAllocation, FusesFramesAndBuildsSpheresWithoutAllocating) {
  humans::Scene scene;
  for (const auto& c : humans::ring_of_sensors(4, {0, 0}, 3.0, 2.2, {0, 0, 1}, 16)) scene.add_sensor(c);
  auto clip = std::make_shared<humans::KinectClip>(
      humans::load_kinect_clip(std::string(humans::kMocapDir) + "/Boxing_Toes.bvh"));
  scene.add_person(std::make_shared<humans::ClipPerformer>(clip, humans::Placement{}));
  const std::vector<humans::Delivery> deliveries = scene.run(3.0);
  tracking::TrackerConfig config;
  tracking::HumanTracker tracker(tracking::nominal_calibration(scene, tracking::EvalConfig{}),
                                 config.fusion);
  tracking::FusedHumans fused;
  protocol::HumanSpheres msg;
  test::CountingTestAllocator counting(getCurrentNewAllocator());
  setCurrentNewAllocator(&counting);
  for (const humans::Delivery& d : deliveries) {
    (void)tracker.add_frame(d.frame, us(d.arrival_s));
    tracker.snapshot(us(d.arrival_s), &fused);
    tracking::make_human_spheres(fused, config.spheres, &msg);
  }
  setCurrentNewAllocator(counting.real_allocator());
  LONGS_EQUAL(0, counting.count);
  CHECK_EQUAL(1u, fused.count);
  CHECK(deliveries.size() > 300);
}
