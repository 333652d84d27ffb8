#include "hybridcell/tracking/body_tracking_import.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hybridcell::tracking {

using hw::JointState;
using nlohmann::json;

// k4abt_joint_id_t: PELVIS 0, SPINE_NAVEL 1, SPINE_CHEST 2, NECK 3, CLAVICLE_LEFT 4,
// SHOULDER_LEFT 5, ELBOW_LEFT 6, WRIST_LEFT 7, HAND_LEFT 8, HANDTIP_LEFT 9, THUMB_LEFT 10,
// CLAVICLE_RIGHT 11, SHOULDER_RIGHT 12, ELBOW_RIGHT 13, WRIST_RIGHT 14, HAND_RIGHT 15,
// HANDTIP_RIGHT 16, THUMB_RIGHT 17, HIP_LEFT 18, KNEE_LEFT 19, ANKLE_LEFT 20, FOOT_LEFT 21,
// HIP_RIGHT 22, KNEE_RIGHT 23, ANKLE_RIGHT 24, FOOT_RIGHT 25, HEAD 26, NOSE 27, EYE_LEFT 28,
// EAR_LEFT 29, EYE_RIGHT 30, EAR_RIGHT 31 (kAzureKinectSource picks 20 of them).
namespace {

constexpr std::size_t kAzureJoints = 32;
// For the export: which of the 20 joints stands in for each Azure joint the model lacks.
constexpr std::array<std::uint8_t, kAzureJoints> kAzureNearest = {
    0,  1,  1,  2,  2,  4,  5,  6,  7,  7,  7, 2, 8, 9, 10, 11,
    11, 11, 12, 13, 14, 15, 16, 17, 18, 19, 3, 3, 3, 3, 3,  3};

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ImportError(where + ": " + what);
}

const json& field(const json& o, const char* key, const std::string& where) {
  if (!o.is_object() || !o.contains(key)) fail(where, std::string("missing \"") + key + "\"");
  return o[key];
}

double number(const json& v, const std::string& where) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) fail(where, "expected a finite number");
  return v.get<double>();
}

std::uint64_t frame_time(const json& v, std::int64_t offset, const std::string& where) {
  if (!v.is_number_integer()) fail(where, "expected an integer time in µs");
  const std::int64_t t = v.get<std::int64_t>() + offset;
  if (t < 0) fail(where, "time before the cell's time base origin (check the clock offset)");
  return static_cast<std::uint64_t>(t);
}

void set_joint(hw::JointSample* s, double x, double y, double z, JointState state) {
  s->position_m = {x, y, z};
  s->state = state;
}

hw::Body azure_body(const json& b, const std::string& where) {
  hw::Body body;
  const json& id = field(b, "body_id", where);
  if (!id.is_number_unsigned() || id.get<std::uint64_t>() > 0xffffffffULL)
    fail(where + ".body_id", "expected an id 0..2^32-1");
  body.body_id = id.get<std::uint32_t>();
  const json& pos = field(b, "joint_positions", where);
  if (!pos.is_array() || pos.size() != kAzureJoints)
    fail(where + ".joint_positions", "expected 32 joints");
  const json* conf = b.contains("joint_confidence") ? &b["joint_confidence"] : nullptr;
  if (conf != nullptr && (!conf->is_array() || conf->size() != kAzureJoints))
    fail(where + ".joint_confidence", "expected 32 levels");
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    const std::size_t k = kAzureKinectSource[j];
    const std::string at = where + ".joint_positions[" + std::to_string(k) + "]";
    const json& p = pos[k];
    if (!p.is_array() || p.size() != 3) fail(at, "expected [x, y, z] in mm");
    JointState state = JointState::kTracked;
    if (conf != nullptr) {
      const json& c = (*conf)[k];
      if (!c.is_number_unsigned() || c.get<unsigned>() > 3)
        fail(where + ".joint_confidence[" + std::to_string(k) + "]", "expected 0..3");
      const unsigned level = c.get<unsigned>();
      state = level == 0   ? JointState::kNotTracked
              : level == 1 ? JointState::kInferred
                           : JointState::kTracked;
    }
    // Depth camera (x right, y down) to Kinect skeleton space (x left, y up): a half turn about z.
    set_joint(&body.joints[j], -number(p[0], at) * 1e-3, -number(p[1], at) * 1e-3,
              number(p[2], at) * 1e-3, state);
  }
  return body;
}

JointState v2_state(const json& s, const std::string& where) {
  if (s.is_string()) {
    const std::string v = s.get<std::string>();
    if (v == "NotTracked") return JointState::kNotTracked;
    if (v == "Inferred") return JointState::kInferred;
    if (v == "Tracked") return JointState::kTracked;
  } else if (s.is_number_unsigned() && s.get<unsigned>() <= 2) {
    return static_cast<JointState>(s.get<unsigned>());
  }
  fail(where, "expected NotTracked, Inferred, Tracked or 0..2");
}

hw::Body v2_body(const json& b, const std::string& where,
                 std::map<std::uint64_t, std::uint32_t>* ids) {
  hw::Body body;
  const json& id = field(b, "TrackingId", where);
  if (!id.is_number_unsigned()) fail(where + ".TrackingId", "expected an unsigned integer");
  const auto it =
      ids->emplace(id.get<std::uint64_t>(), static_cast<std::uint32_t>(ids->size() + 1)).first;
  body.body_id = it->second;
  const json& joints = field(b, "Joints", where);
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    const std::string at = where + ".Joints." + kKinectV2Source[j];
    const json& joint = field(joints, kKinectV2Source[j], where + ".Joints");
    const json& p = field(joint, "Position", at);
    set_joint(&body.joints[j], number(field(p, "X", at + ".Position"), at + ".Position.X"),
              number(field(p, "Y", at + ".Position"), at + ".Position.Y"),
              number(field(p, "Z", at + ".Position"), at + ".Position.Z"),
              v2_state(field(joint, "TrackingState", at), at + ".TrackingState"));
  }
  return body;
}

}  // namespace

std::vector<hw::SkeletonFrame> parse_body_tracking(const std::string& text,
                                                   const std::string& source,
                                                   const ImportConfig& config) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw ImportError(source + ": not valid JSON");
  const json& frames = field(j, "frames", source);
  if (!frames.is_array()) fail(source + ": frames", "expected an array");
  const bool azure = config.format == BodyFormat::kAzureKinect;
  std::map<std::uint64_t, std::uint32_t> v2_ids;
  std::vector<hw::SkeletonFrame> out;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const std::string where = source + ": frames[" + std::to_string(i) + "]";
    const json& f = frames[i];
    hw::SkeletonFrame frame;
    frame.sensor_id = config.sensor_id;
    frame.frame_seq = static_cast<std::uint32_t>(i + 1);
    const char* time_key = azure ? "timestamp_usec" : "relative_time_us";
    frame.capture_time_us =
        frame_time(field(f, time_key, where), config.clock_offset_us, where + "." + time_key);
    const json& bodies = field(f, "bodies", where);
    if (!bodies.is_array()) fail(where + ".bodies", "expected an array");
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      const std::string at = where + ".bodies[" + std::to_string(k) + "]";
      if (!azure && !field(bodies[k], "IsTracked", at).get<bool>()) continue;
      if (frame.body_count == hw::kMaxBodiesPerFrame) fail(at, "more than 6 bodies");
      frame.bodies[frame.body_count++] =
          azure ? azure_body(bodies[k], at) : v2_body(bodies[k], at, &v2_ids);
    }
    const hw::FrameCheck check = hw::check_frame(frame);
    if (check != hw::FrameCheck::kOk) fail(where, hw::to_string(check));
    out.push_back(frame);
  }
  return out;
}

std::vector<hw::SkeletonFrame> load_body_tracking(const std::string& path,
                                                  const ImportConfig& config) {
  std::ifstream in(path);
  if (!in) throw ImportError("cannot open body tracking file " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_body_tracking(ss.str(), path, config);
}

std::string to_azure_kinect_json(const std::vector<hw::SkeletonFrame>& frames) {
  std::array<int, kAzureJoints> from{};  // Azure joint -> model joint, -1 when it stands in
  from.fill(-1);
  for (std::size_t j = 0; j < hw::kJointCount; ++j)
    from[kAzureKinectSource[j]] = static_cast<int>(j);
  json out_frames = json::array();
  for (const hw::SkeletonFrame& f : frames) {
    json bodies = json::array();
    for (std::size_t b = 0; b < f.body_count; ++b) {
      json pos = json::array();
      json conf = json::array();
      for (std::size_t k = 0; k < kAzureJoints; ++k) {
        const hw::JointSample& s =
            f.bodies[b].joints[from[k] >= 0 ? static_cast<std::size_t>(from[k]) : kAzureNearest[k]];
        const bool own = from[k] >= 0;
        // Kinect skeleton space back to the depth camera frame, in mm, rounded to 0.1 mm.
        const auto mm = [](double v) { return std::round(v * 1e4) / 10.0; };
        pos.push_back({mm(-s.position_m[0]), mm(-s.position_m[1]), mm(s.position_m[2])});
        conf.push_back(!own || s.state == JointState::kNotTracked ? 0
                       : s.state == JointState::kInferred         ? 1
                                                                  : 2);
      }
      bodies.push_back(
          {{"body_id", f.bodies[b].body_id}, {"joint_positions", pos}, {"joint_confidence", conf}});
    }
    out_frames.push_back({{"frame_id", out_frames.size()},
                          {"timestamp_usec", f.capture_time_us},
                          {"num_bodies", f.body_count},
                          {"bodies", bodies}});
  }
  return json{{"k4abt_sdk_version", "1.1.2"},
              {"source_file", "hybridcell simulation"},
              {"frames", out_frames}}
             .dump() +
         "\n";
}

}  // namespace hybridcell::tracking
