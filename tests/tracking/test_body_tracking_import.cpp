// Kinect v2 and Azure Kinect body-tracking JSON exports mapped to the 20-joint model
// (body_tracking_import.hpp): the joint tables and axes, the shipped recording made from the
// CMU clips (data/tracking/cmu_clips_azure_kinect.json) fused by the tracker, and malformed files.
#include <cmath>
#include <string>

#include "error_of.hpp"
#include "hybridcell/tracking/body_tracking_import.hpp"
#include "hybridcell/tracking/fusion.hpp"

#include <CppUTest/TestHarness.h>

using namespace hybridcell;
using namespace hybridcell::tracking;

namespace {

// One Azure Kinect frame: joint k at (k, 100 + k, 2000 + k) mm, confidence k mod 4.
std::string azure_frame() {
  std::string pos, conf;
  for (int k = 0; k < 32; ++k) {
    pos += std::string(k ? "," : "") + "[" + std::to_string(k) + "," + std::to_string(100 + k) +
           "," + std::to_string(2000 + k) + "]";
    conf += std::string(k ? "," : "") + std::to_string(k % 4);
  }
  return "{\"frames\":[{\"timestamp_usec\":5000,\"bodies\":[{\"body_id\":3,\"joint_positions\":[" +
         pos + "],\"joint_confidence\":[" + conf + "]}]}]}";
}

std::string v2_frame(std::uint64_t id, const char* spine_base_state) {
  static const char* kNames[] = {
      "SpineBase",     "SpineMid",    "Neck",      "Head",          "ShoulderLeft",
      "ElbowLeft",     "WristLeft",   "HandLeft",  "ShoulderRight", "ElbowRight",
      "WristRight",    "HandRight",   "HipLeft",   "KneeLeft",      "AnkleLeft",
      "FootLeft",      "HipRight",    "KneeRight", "AnkleRight",    "FootRight",
      "SpineShoulder", "HandTipLeft", "ThumbLeft", "HandTipRight",  "ThumbRight"};
  std::string joints;
  for (int k = 0; k < 25; ++k) {
    joints +=
        std::string(k ? "," : "") + "\"" + kNames[k] + "\":{\"JointType\":" + std::to_string(k) +
        ",\"Position\":{\"X\":" + std::to_string(0.01 * k) +
        ",\"Y\":1,\"Z\":2},\"TrackingState\":" + (k == 0 ? spine_base_state : "\"Tracked\"") + "}";
  }
  return "{\"TrackingId\":" + std::to_string(id) + ",\"IsTracked\":true,\"Joints\":{" + joints +
         "}}";
}

std::string error_of(const std::string& text, BodyFormat format) {
  ImportConfig c;
  c.format = format;
  return test::error_of([&] { (void)parse_body_tracking(text, "f.json", c); });
}

}  // namespace

TEST_GROUP(BodyTrackingImport){};

TEST(BodyTrackingImport, MapsAzureKinectJointsToTheTwentyJointModelInKinectSkeletonAxes) {
  ImportConfig c;
  c.sensor_id = 7;
  c.clock_offset_us = 1000;
  const auto frames = parse_body_tracking(azure_frame(), "mem", c);
  LONGS_EQUAL(1, frames.size());
  LONGS_EQUAL(7, frames[0].sensor_id);
  LONGS_EQUAL(6000, frames[0].capture_time_us);
  const hw::Body& b = frames[0].bodies[0];
  LONGS_EQUAL(3, b.body_id);
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    const int k = kAzureKinectSource[j];
    DOUBLES_EQUAL(-k * 1e-3, b.joints[j].position_m[0], 1e-12);          // x right → x left
    DOUBLES_EQUAL(-(100 + k) * 1e-3, b.joints[j].position_m[1], 1e-12);  // y down → y up
    DOUBLES_EQUAL((2000 + k) * 1e-3, b.joints[j].position_m[2], 1e-12);
    const auto want = k % 4 == 0   ? hw::JointState::kNotTracked
                      : k % 4 == 1 ? hw::JointState::kInferred
                                   : hw::JointState::kTracked;
    CHECK(want == b.joints[j].state);
  }
  LONGS_EQUAL(3, kAzureKinectSource[hw::index(hw::Joint::kShoulderCenter)]);  // NECK
  LONGS_EQUAL(26, kAzureKinectSource[hw::index(hw::Joint::kHead)]);
}

TEST(BodyTrackingImport, MapsKinectV2JointsByNameAndNumbersItsTrackingIds) {
  const std::string text = "{\"frames\":[{\"relative_time_us\":0,\"bodies\":[" +
                           v2_frame(72057594037928000ULL, "\"Inferred\"") +
                           "]},{\"relative_time_us\":33333,\"bodies\":[" +
                           v2_frame(72057594037928001ULL, "2") + "," +
                           v2_frame(72057594037928000ULL, "0") + "]}]}";
  ImportConfig c;
  c.format = BodyFormat::kKinectV2;
  const auto frames = parse_body_tracking(text, "mem", c);
  LONGS_EQUAL(2, frames.size());
  LONGS_EQUAL(1, frames[0].bodies[0].body_id);
  LONGS_EQUAL(2, frames[1].bodies[0].body_id);
  LONGS_EQUAL(1, frames[1].bodies[1].body_id);
  CHECK(hw::JointState::kInferred == frames[0].bodies[0].joints[0].state);
  CHECK(hw::JointState::kNotTracked == frames[1].bodies[1].joints[0].state);
  // ShoulderCenter is v2's SpineShoulder (index 20), not its Neck (2).
  DOUBLES_EQUAL(
      0.20, frames[0].bodies[0].joints[hw::index(hw::Joint::kShoulderCenter)].position_m[0], 1e-9);
  DOUBLES_EQUAL(0.03, frames[0].bodies[0].joints[hw::index(hw::Joint::kHead)].position_m[0], 1e-9);
}

TEST(BodyTrackingImport, NamesFileFrameBodyAndFieldOfAMalformedExport) {
  STRCMP_EQUAL("f.json: not valid JSON",
               error_of("{\"frames\":[", BodyFormat::kAzureKinect).c_str());
  STRCMP_EQUAL("f.json: missing \"frames\"", error_of("{}", BodyFormat::kAzureKinect).c_str());
  std::string short_joints = azure_frame();
  short_joints.replace(short_joints.find("[0,100,2000],"), 13, "");
  STRCMP_EQUAL("f.json: frames[0].bodies[0].joint_positions: expected 32 joints",
               error_of(short_joints, BodyFormat::kAzureKinect).c_str());
  std::string bad_number = azure_frame();
  bad_number.replace(bad_number.find("[26,126,2026]"), 13, "[26,\"x\",2026]");
  STRCMP_EQUAL("f.json: frames[0].bodies[0].joint_positions[26]: expected a finite number",
               error_of(bad_number, BodyFormat::kAzureKinect).c_str());
  STRCMP_EQUAL("f.json: frames[0]: missing \"timestamp_usec\"",
               error_of("{\"frames\":[{\"bodies\":[]}]}", BodyFormat::kAzureKinect).c_str());
  std::string bad_state =
      "{\"frames\":[{\"relative_time_us\":0,\"bodies\":[" + v2_frame(5, "\"Maybe\"") + "]}]}";
  STRCMP_EQUAL(
      "f.json: frames[0].bodies[0].Joints.SpineBase.TrackingState: expected NotTracked, Inferred, "
      "Tracked or 0..2",
      error_of(bad_state, BodyFormat::kKinectV2).c_str());
  std::string no_knee =
      "{\"frames\":[{\"relative_time_us\":0,\"bodies\":[" + v2_frame(5, "2") + "]}]}";
  no_knee.replace(no_knee.find("\"KneeLeft\""), 10, "\"KneeLeftX\"");
  STRCMP_EQUAL("f.json: frames[0].bodies[0].Joints: missing \"KneeLeft\"",
               error_of(no_knee, BodyFormat::kKinectV2).c_str());
}

TEST(BodyTrackingImport, ExportsAndImportsAzureKinectFramesUnchangedToATenthOfAMillimetre) {
  const auto frames = parse_body_tracking(azure_frame(), "mem", ImportConfig{});
  const auto back = parse_body_tracking(to_azure_kinect_json(frames), "mem", ImportConfig{});
  LONGS_EQUAL(1, back.size());
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    for (int a = 0; a < 3; ++a) {
      DOUBLES_EQUAL(frames[0].bodies[0].joints[j].position_m[a],
                    back[0].bodies[0].joints[j].position_m[a], 1e-4);
    }
    CHECK(frames[0].bodies[0].joints[j].state == back[0].bodies[0].joints[j].state);
  }
}

TEST(BodyTrackingImport, ReadsTheShippedRecordingOfTheCmuClipsAndTheTrackerFollowsBothPeople) {
  ImportConfig c;
  c.sensor_id = 1;
  const auto frames =
      load_body_tracking(std::string(HC_TRACKING_DATA_DIR) + "/cmu_clips_azure_kinect.json", c);
  LONGS_EQUAL(87, frames.size());
  Calibration cal;
  cal.sensors.push_back(SensorPose{1, "azure", Eigen::Isometry3d::Identity()});
  HumanTracker tracker(cal, FusionConfig{});
  for (const hw::SkeletonFrame& f : frames) {
    LONGS_EQUAL(static_cast<long>(FrameStatus::kOk),
                static_cast<long>(tracker.add_frame(f, f.capture_time_us + 60000)));
    // Forearms of real sizes: the export kept the joints apart and in metres.
    for (std::size_t b = 0; b < f.body_count; ++b) {
      const hw::JointSample& elbow = f.bodies[b].joints[hw::index(hw::Joint::kElbowLeft)];
      const hw::JointSample& wrist = f.bodies[b].joints[hw::index(hw::Joint::kWristLeft)];
      if (elbow.state != hw::JointState::kTracked || wrist.state != hw::JointState::kTracked)
        continue;
      const auto& e = elbow.position_m;
      const auto& w = wrist.position_m;
      const double len =
          std::sqrt(std::pow(e[0] - w[0], 2) + std::pow(e[1] - w[1], 2) + std::pow(e[2] - w[2], 2));
      CHECK_TEXT(len > 0.1 && len < 0.5, std::to_string(len).c_str());
    }
  }
  FusedHumans fused;
  tracker.snapshot(frames.back().capture_time_us + 60000, &fused);
  int tracked = 0;
  for (std::size_t k = 0; k < fused.count; ++k)
    tracked += fused.tracks[k].state != protocol::TrackingState::kLost ? 1 : 0;
  LONGS_EQUAL(2, tracked);
}
