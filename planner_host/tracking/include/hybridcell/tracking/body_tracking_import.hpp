// Recordings of commercial body trackers in their JSON exports, mapped to the 20-joint Kinect v1
// model every skeleton input speaks (hw/skeleton.hpp; mapping table in docs/tracking.md):
//
// Azure Kinect: the Body Tracking SDK's offline_processor export, 32 joints (k4abt_joint_id_t
//   order), millimetres in the depth camera frame (x right, y down, z forward):
//     {"joint_names":[...],"frames":[{"timestamp_usec":T,"bodies":[{"body_id":1,
//       "joint_positions":[[x,y,z],...32],"joint_confidence":[0..3,...32] (optional)}]}]}
//   Confidence NONE → not tracked, LOW → inferred, MEDIUM/HIGH → tracked; absent → tracked.
// Kinect v2: frames of the SDK's Body objects as serialised by Json.NET (there is no official
//   export; this is the shape C# recorders write), 25 joints by JointType name, metres in
//   camera space (x left, y up, z forward, as v1):
//     {"frames":[{"relative_time_us":T,"bodies":[{"TrackingId":N,"IsTracked":true,
//       "Joints":{"SpineBase":{"Position":{"X":x,"Y":y,"Z":z},"TrackingState":"Tracked"},...}}]}]}
//   TrackingState as name or 0..2; bodies with IsTracked false are skipped.
//
// Frame times: the file's time plus `clock_offset_us` (device clock → the cell's time base).
// Body ids: Kinect v2's 64-bit TrackingIds are numbered 1, 2, ... in order of appearance.
// Parsing throws ImportError naming file, frame, body and field; allocates (JSON DOM, vectors).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "hybridcell/hw/skeleton.hpp"

namespace hybridcell::tracking {

class ImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class BodyFormat : std::uint8_t { kAzureKinect, kKinectV2 };

struct ImportConfig {
  BodyFormat format = BodyFormat::kAzureKinect;
  std::uint16_t sensor_id = 1;
  std::int64_t clock_offset_us = 0;
};

// `source` names the text in error messages (usually the file path).
std::vector<hw::SkeletonFrame> parse_body_tracking(const std::string& text,
                                                   const std::string& source,
                                                   const ImportConfig& config);
std::vector<hw::SkeletonFrame> load_body_tracking(const std::string& path,
                                                  const ImportConfig& config);

// The inverse, for test data: one sensor's frames as an Azure Kinect export. Joints the 20-joint
// model lacks (clavicles, hand tips, thumbs, face, chest) get the nearest mapped joint's position
// and confidence NONE, so an import ignores them.
std::string to_azure_kinect_json(const std::vector<hw::SkeletonFrame>& frames);

// The source joint each of the 20 joints is taken from (docs/tracking.md's table): Azure Kinect
// by k4abt_joint_id_t (PELVIS 0, SPINE_NAVEL 1, NECK 3, SHOULDER_LEFT 5 ... FOOT_RIGHT 25,
// HEAD 26), Kinect v2 by JointType name.
inline constexpr std::array<std::uint8_t, hw::kJointCount> kAzureKinectSource = {
    0, 1, 3, 26, 5, 6, 7, 8, 12, 13, 14, 15, 18, 19, 20, 21, 22, 23, 24, 25};
inline constexpr std::array<const char*, hw::kJointCount> kKinectV2Source = {
    "SpineBase",  "SpineMid",  "SpineShoulder", "Head",          "ShoulderLeft",
    "ElbowLeft",  "WristLeft", "HandLeft",      "ShoulderRight", "ElbowRight",
    "WristRight", "HandRight", "HipLeft",       "KneeLeft",      "AnkleLeft",
    "FootLeft",   "HipRight",  "KneeRight",     "AnkleRight",    "FootRight"};

}  // namespace hybridcell::tracking
