// The sphere model published to the safety loop.
#include <cmath>

#include "hybridcell/tracking/sphere_model.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;

namespace {

tracking::TrackView straight_arm_view(double sigma) {
  tracking::TrackView v;
  v.id = 9;
  v.state = protocol::TrackingState::kTracked;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    v.position[j] = Eigen::Vector3d(0.1 * static_cast<double>(j), 0, 1);
    v.sigma_m[j] = sigma;
    v.visible[j] = true;
  }
  return v;
}

}  // namespace

TEST_GROUP(SphereModel) {
  tracking::SphereModelConfig config;
};

TEST(SphereModel, WrapsEveryBoneAndTheHeadAndHandsWithinTheProtocolCapacity) {
  protocol::Human h;
  tracking::make_spheres(straight_arm_view(0.0), config, &h);
  CHECK_EQUAL(22, h.sphere_count);
  CHECK(h.sphere_count <= protocol::kMaxSpheresPerHuman);
  CHECK_EQUAL(9, h.id);
  // Each bone sphere contains both of its joints with the limb's half thickness to spare.
  for (std::size_t b = 0; b < hw::kBoneCount; ++b) {
    const protocol::Sphere& s = h.spheres[b];
    const Eigen::Vector3d c(s.x, s.y, s.z);
    for (const hw::Joint j : {hw::kBones[b].parent, hw::kBones[b].child}) {
      const double d = (c - straight_arm_view(0).position[hw::index(j)]).norm();
      CHECK(d + config.limb_radius_m[b] <= static_cast<double>(s.radius) + 1e-6);
    }
    CHECK_EQUAL(255, s.quality);
  }
}

TEST(SphereModel, PadsRadiiByThePositionUncertainty) {
  protocol::Human tight;
  protocol::Human loose;
  tracking::make_spheres(straight_arm_view(0.0), config, &tight);
  tracking::make_spheres(straight_arm_view(0.02), config, &loose);
  for (std::size_t s = 0; s < tight.sphere_count; ++s) {
    DOUBLES_EQUAL(static_cast<double>(tight.spheres[s].radius) + 3 * 0.02,
                  static_cast<double>(loose.spheres[s].radius), 1e-5);
  }
  protocol::Human lost;
  tracking::make_spheres(straight_arm_view(10.0), config, &lost);
  DOUBLES_EQUAL(static_cast<double>(tight.spheres[0].radius) + config.max_pad_m,
                static_cast<double>(lost.spheres[0].radius), 1e-5);
}

TEST(SphereModel, FlagsMoreHumansThanTheProtocolCarriesAsImplausible) {
  tracking::FusedHumans f;
  f.count = protocol::kMaxHumans + 1;
  for (std::size_t i = 0; i < f.count; ++i) f.tracks[i] = straight_arm_view(0.01);
  f.capture_time_us = 1234;
  protocol::HumanSpheres msg;
  tracking::make_human_spheres(f, config, &msg);
  CHECK_EQUAL(protocol::kMaxHumans, msg.human_count);
  CHECK(msg.capture_time_us == 1234);
  CHECK(msg.humans[protocol::kMaxHumans - 1].state == protocol::TrackingState::kImplausible);
  CHECK(msg.humans[0].state == protocol::TrackingState::kTracked);
}

TEST(SphereModel, ReportsABoneTooLongForABodyAsImplausibleInsteadOfAnOversizedSphere) {
  tracking::TrackView v = straight_arm_view(10.0);  // lost joints: maximal padding
  v.position[hw::index(hw::kBones[13].child)] += Eigen::Vector3d(1.2, 0, 0);  // a drifted joint
  protocol::Human h;
  tracking::make_spheres(v, config, &h);
  CHECK(h.state == protocol::TrackingState::kImplausible);
  for (std::size_t s = 0; s < h.sphere_count; ++s) {
    CHECK(static_cast<double>(h.spheres[s].radius) <= config.max_radius_m);
  }
}

TEST(SphereModel, SendsTheTrackersUncertaintyInMillimetresRoundedUp) {
  LONGS_EQUAL(0, tracking::uncertainty_mm(0.0));
  LONGS_EQUAL(0, tracking::uncertainty_mm(-0.01));
  LONGS_EQUAL(0, tracking::uncertainty_mm(NAN));
  LONGS_EQUAL(20, tracking::uncertainty_mm(0.0195));
  LONGS_EQUAL(55, tracking::uncertainty_mm(0.0545));
  LONGS_EQUAL(protocol::kMaxTrackingUncertaintyMm, tracking::uncertainty_mm(7.0));
  tracking::FusedHumans f;
  f.count = 1;
  f.tracks[0] = straight_arm_view(0.01);
  f.uncertainty_m = 0.0545;
  protocol::HumanSpheres msg;
  tracking::make_human_spheres(f, config, &msg);
  LONGS_EQUAL(55, msg.tracking_uncertainty_mm);
  CHECK(msg.humans[0].state == protocol::TrackingState::kTracked);
}

TEST(SphereModel, ReportsEveryoneLostWhenTheTrackerIsUnsureBeyondWhatTheProtocolCarries) {
  tracking::FusedHumans f;
  f.count = 2;
  f.tracks[0] = straight_arm_view(0.01);
  f.tracks[1] = straight_arm_view(0.01);
  f.uncertainty_m = 0.6;
  protocol::HumanSpheres msg;
  tracking::make_human_spheres(f, config, &msg);
  LONGS_EQUAL(protocol::kMaxTrackingUncertaintyMm, msg.tracking_uncertainty_mm);
  CHECK(msg.humans[0].state == protocol::TrackingState::kLost);
  CHECK(msg.humans[1].state == protocol::TrackingState::kLost);
}
