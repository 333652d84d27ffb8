#include "hybridcell/recording/cell_recorder.hpp"

#include <time.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "schemas.hpp"

namespace hybridcell::recording {
namespace {

using nlohmann::json;

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

json time_of(std::uint64_t ns) {
  return {{"sec", ns / 1'000'000'000U}, {"nsec", ns % 1'000'000'000U}};
}

// Rounded to 0.1 mm (and 1 µrad for joints): far below the sensors' noise, and a third of the
// text of a float printed in full, which made a 40 s session 56 MB.
double mm10(double v) { return std::round(v * 1e4) / 1e4; }
double mm10(float v) { return mm10(static_cast<double>(v)); }

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

const char* state_name(hw::JointState s) {
  switch (s) {
    case hw::JointState::kTracked:
      return "tracked";
    case hw::JointState::kInferred:
      return "inferred";
    case hw::JointState::kNotTracked:
      break;
  }
  return "not_tracked";
}

const char* state_name(protocol::TrackingState s) {
  switch (s) {
    case protocol::TrackingState::kTracked:
      return "tracked";
    case protocol::TrackingState::kOccluded:
      return "occluded";
    case protocol::TrackingState::kLost:
      return "lost";
    case protocol::TrackingState::kImplausible:
      return "implausible";
  }
  return "lost";
}

// Green while tracked, amber while predicted, red when the track stops the robot.
json color_of(protocol::TrackingState s) {
  if (s == protocol::TrackingState::kTracked)
    return {{"r", 0.1}, {"g", 0.8}, {"b", 0.2}, {"a", 0.6}};
  if (s == protocol::TrackingState::kOccluded)
    return {{"r", 1.0}, {"g", 0.7}, {"b", 0.0}, {"a", 0.6}};
  return {{"r", 0.9}, {"g", 0.1}, {"b", 0.1}, {"a", 0.6}};
}

// foxglove.Log levels: 2 info, 3 warning, 4 error.
int level_of(const std::string& kind) {
  if (kind.find("fail") != std::string::npos || kind.find("error") != std::string::npos) return 4;
  if (kind.find("stop") != std::string::npos || kind.find("reject") != std::string::npos) return 3;
  return 2;
}

}  // namespace

bool CellRecorder::open(const CellRecorderConfig& config, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  config_ = config;
  offset_ns_ = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);
  if (writer_.open(config.path, config.mcap) != McapStatus::kOk) {
    *error = writer_.error();
    return false;
  }
  const auto channel = [&](std::string_view schema_name, std::string_view schema,
                           const std::string& topic) {
    return writer_.add_channel(schema_id(schema_name, schema), topic, "json");
  };
  log_ = channel("hybridcell.CellLogRecord", schemas::kCellLogRecord, "/cell/log");
  decisions_ = channel("foxglove.Log", schemas::kLog, "/cell/decisions");
  scene_ = channel("foxglove.SceneUpdate", schemas::kSceneUpdate, "/tracking/spheres");
  humans_ = channel("hybridcell.HumanSpheres", schemas::kHumanSpheres, "/tracking/humans");
  joints_ = channel("hybridcell.JointState", schemas::kJointState, "/robot/joint_states");
  safety_ = channel("hybridcell.SafetyStatus", schemas::kSafetyStatus, "/safety/status");
  const McapStatus m =
      writer_.add_metadata("hybridcell", {{"format", "hybridcell-cell-recording/1"},
                                          {"config", config.config_file},
                                          {"scenario", config.scenario},
                                          {"unix_minus_monotonic_ns", std::to_string(offset_ns_)}});
  if (m != McapStatus::kOk || safety_ == 0) {
    *error =
        writer_.error().empty() ? config.path + ": cannot register the channels" : writer_.error();
    return false;
  }
  return true;
}

// Under mutex_: each schema is written once, at its first channel.
std::uint16_t CellRecorder::schema_id(std::string_view name, std::string_view text) {
  std::uint16_t& id = schema_ids_[std::string(name)];
  if (id == 0) id = writer_.add_schema(name, "jsonschema", text);
  return id;
}

// Under mutex_: a channel whose topic is known only from the data (a sensor id, a control point).
std::uint16_t CellRecorder::lazy_channel(const std::string& topic, std::string_view schema_name,
                                         std::string_view schema) {
  std::uint16_t& channel = lazy_channels_[topic];
  if (channel == 0 && writer_.is_open())
    channel = writer_.add_channel(schema_id(schema_name, schema), topic, "json");
  return channel;
}

std::uint64_t CellRecorder::unix_ns(std::uint64_t monotonic_us) const {
  return static_cast<std::uint64_t>(static_cast<std::int64_t>(monotonic_us * 1000U) + offset_ns_);
}

// Under mutex_.
void CellRecorder::put(std::uint16_t channel, std::uint64_t log_us, std::uint64_t publish_us,
                       const std::string& text) {
  if (failed_ || !writer_.is_open()) return;
  if (writer_.write(channel, unix_ns(log_us), unix_ns(publish_us), text) != McapStatus::kOk)
    failed_ = true;
}

void CellRecorder::log_line(const std::string& line, std::uint64_t now_us) {
  const json j = json::parse(line, nullptr, false);
  std::uint64_t t_us = now_us;
  if (j.is_object() && j.contains("t") && j["t"].is_number() && j["t"].get<double>() >= 0) {
    t_us = static_cast<std::uint64_t>(std::llround(j["t"].get<double>() * 1e6));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  put(log_, now_us, t_us, line);
  if (j.is_object() && j.value("type", "") == "decision") {
    const std::string kind = j.value("kind", ""), part = j.value("part", "");
    put(decisions_, now_us, t_us,
        dump({{"timestamp", time_of(unix_ns(t_us))},
              {"level", level_of(kind)},
              {"message", (part.empty() ? "" : part + ": ") + j.value("text", "")},
              {"name", kind},
              {"file", ""},
              {"line", 0}}));
  }
}

void CellRecorder::skeleton(const hw::SkeletonFrame& f, std::string_view status,
                            std::uint64_t now_us) {
  json bodies = json::array();
  for (std::size_t b = 0; b < f.body_count && b < hw::kMaxBodiesPerFrame; ++b) {
    json joints = json::array();
    for (std::size_t k = 0; k < hw::kJointCount; ++k) {
      const hw::JointSample& s = f.bodies[b].joints[k];
      joints.push_back({{"name", hw::joint_name(static_cast<hw::Joint>(k))},
                        {"x", mm10(s.position_m[0])},
                        {"y", mm10(s.position_m[1])},
                        {"z", mm10(s.position_m[2])},
                        {"state", state_name(s.state)}});
    }
    bodies.push_back({{"body_id", f.bodies[b].body_id}, {"joints", joints}});
  }
  const std::string text = dump({{"sensor_id", f.sensor_id},
                                 {"frame_seq", f.frame_seq},
                                 {"capture_time_us", f.capture_time_us},
                                 {"status", status},
                                 {"bodies", bodies}});
  std::lock_guard<std::mutex> lock(mutex_);
  const std::uint16_t channel =
      lazy_channel("/sensors/" + std::to_string(f.sensor_id) + "/skeleton",
                   "hybridcell.SkeletonFrame", schemas::kSkeletonFrame);
  if (channel != 0) put(channel, now_us, f.capture_time_us, text);
}

void CellRecorder::spheres(const protocol::HumanSpheres& hs, std::uint64_t now_us) {
  json entities = json::array(), humans = json::array();
  const std::uint64_t stamp = unix_ns(hs.capture_time_us);
  for (std::size_t p = 0; p < hs.human_count && p < protocol::kMaxHumans; ++p) {
    const protocol::Human& h = hs.humans[p];
    json spheres = json::array(), raw = json::array();
    for (std::size_t k = 0; k < h.sphere_count && k < protocol::kMaxSpheresPerHuman; ++k) {
      const protocol::Sphere& s = h.spheres[k];
      const double d = mm10(2.0 * static_cast<double>(s.radius));
      const json at = {{"x", mm10(s.x)}, {"y", mm10(s.y)}, {"z", mm10(s.z)}};
      spheres.push_back(
          {{"pose", {{"position", at}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}}},
           {"size", {{"x", d}, {"y", d}, {"z", d}}},
           {"color", color_of(h.state)}});
      raw.push_back({{"x", at["x"]},
                     {"y", at["y"]},
                     {"z", at["z"]},
                     {"radius", mm10(s.radius)},
                     {"quality", std::round(s.quality / 0.255) / 1000.0}});
    }
    const json empty = json::array();
    // Lifetime 0.5 s: a person the tracker stops reporting disappears from the 3D view.
    entities.push_back({{"timestamp", time_of(stamp)},
                        {"frame_id", "cell"},
                        {"id", "human-" + std::to_string(h.id)},
                        {"lifetime", {{"sec", 0}, {"nsec", 500'000'000}}},
                        {"frame_locked", false},
                        {"metadata", {{{"key", "state"}, {"value", state_name(h.state)}}}},
                        {"spheres", spheres},
                        {"arrows", empty},
                        {"cubes", empty},
                        {"cylinders", empty},
                        {"lines", empty},
                        {"triangles", empty},
                        {"texts", empty},
                        {"models", empty}});
    humans.push_back({{"id", h.id}, {"state", state_name(h.state)}, {"spheres", raw}});
  }
  const std::string scene = dump({{"deletions", json::array()}, {"entities", entities}});
  const std::string raw = dump({{"capture_time_us", hs.capture_time_us},
                                {"tracking_uncertainty_mm", hs.tracking_uncertainty_mm},
                                {"humans", humans}});
  std::lock_guard<std::mutex> lock(mutex_);
  put(scene_, now_us, hs.capture_time_us, scene);
  put(humans_, now_us, hs.capture_time_us, raw);
}

void CellRecorder::joints(const std::vector<double>& q, std::uint64_t now_us) {
  std::vector<std::string> names = config_.joint_names;
  names.reserve(q.size());
  for (std::size_t i = names.size(); i < q.size(); ++i)
    names.push_back("a" + std::to_string(i + 1));
  names.resize(q.size());
  std::vector<double> position;
  position.reserve(q.size());
  for (double v : q) position.push_back(std::round(v * 1e6) / 1e6);
  const std::string text =
      dump({{"header", {{"stamp", time_of(unix_ns(now_us))}, {"frame_id", "robot_base"}}},
            {"name", names},
            {"position", position},
            {"velocity", json::array()},
            {"effort", json::array()}});
  std::lock_guard<std::mutex> lock(mutex_);
  put(joints_, now_us, now_us, text);
}

void CellRecorder::safety(const SafetyRecord& s, std::uint64_t now_us) {
  const protocol::SafetyStatus& st = s.status;
  const std::string text = dump({{"mode", s.mode},
                                 {"reason", s.reason},
                                 {"reasons", st.reasons},
                                 {"min_separation_m", mm10(st.min_separation_m)},
                                 {"required_separation_m", mm10(st.required_separation_m)},
                                 {"speed_override_pct", st.speed_override_pct},
                                 {"cycle_count", st.cycle_count},
                                 {"overrun_count", st.overrun_count},
                                 {"rejected_count", st.rejected_count},
                                 {"received_us", s.received_us}});
  std::lock_guard<std::mutex> lock(mutex_);
  put(safety_, now_us, s.received_us, text);
}

bool CellRecorder::close(std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  const McapStatus s = writer_.close();
  if (s != McapStatus::kOk || failed_) {
    *error = writer_.error().empty() ? config_.path + ": a message could not be recorded"
                                     : writer_.error();
    return false;
  }
  return true;
}

bool CellRecorder::ok() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !failed_ && writer_.error().empty();
}

std::string CellRecorder::error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return writer_.error();
}

}  // namespace hybridcell::recording
