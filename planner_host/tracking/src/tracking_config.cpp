#include "hybridcell/tracking/tracking_config.hpp"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

namespace hybridcell::tracking {
namespace {

using nlohmann::json;

struct Field {
  double* value;
  double min;
  double max;
};

void read_section(const json& j, const std::string& name, const std::map<std::string, Field>& fields,
                  const std::string& source) {
  if (!j.contains(name)) return;
  const json& s = j[name];
  if (!s.is_object()) throw ConfigError(source + ": \"" + name + "\" must be an object");
  for (const auto& [key, v] : s.items()) {
    const auto it = fields.find(key);
    std::string where = source;
    where.append(": ").append(name).append(".").append(key);
    if (it == fields.end()) throw ConfigError(where + ": unknown key");
    if (!v.is_number()) throw ConfigError(where + ": must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < it->second.min || x > it->second.max) {
      throw ConfigError(where + ": " + std::to_string(x) + " outside [" +
                        std::to_string(it->second.min) + ", " + std::to_string(it->second.max) + "]");
    }
    *it->second.value = x;
  }
}

// The section's true/false keys, taken out of it (the rest is numbers, read by read_section).
json take_flags(const json& j, const std::string& name, const std::map<std::string, bool*>& flags,
                const std::string& source) {
  json rest = json::object();
  if (!j.contains(name)) return rest;
  const json& s = j[name];
  if (!s.is_object()) throw ConfigError(source + ": \"" + name + "\" must be an object");
  for (const auto& [key, v] : s.items()) {
    const auto it = flags.find(key);
    if (it == flags.end()) {
      rest[key] = v;
      continue;
    }
    if (!v.is_boolean()) {
      std::string where = source;
      where.append(": ").append(name).append(".").append(key).append(": must be true or false");
      throw ConfigError(where);
    }
    *it->second = v.get<bool>();
  }
  json wrapped = json::object();
  wrapped[name] = rest;
  return wrapped;
}

}  // namespace

std::string bone_name(std::size_t bone) {
  return std::string(hw::joint_name(hw::kBones[bone].parent)) + "-" +
         hw::joint_name(hw::kBones[bone].child);
}

TrackerConfig parse_tracker_config(const std::string& text, const std::string& source) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw ConfigError(source + ": not a JSON object");
  for (const auto& [key, v] : j.items()) {
    if (key != "filter" && key != "noise" && key != "fusion" && key != "spheres" &&
        key != "limb_radius_m" && key != "uncertainty" && key != "calibration_check" &&
        key != "comment") {
      std::string what = source;
      what.append(": unknown section \"").append(key).append("\"");
      throw ConfigError(what);
    }
  }
  TrackerConfig c;
  FusionConfig& f = c.fusion;
  double confirm_hits = f.confirm_hits;
  double min_joints = f.min_joints;
  double frozen_after_frames = f.frozen_after_frames;
  double bone_min_samples = f.bone_min_samples;
  double bone_iterations = f.bone_iterations;
  double bone_learn_samples = f.bone_learn_samples;
  read_section(j, "filter",
               {{"accel_psd", {&f.filter.accel_psd, 1e-3, 1e3}},
                {"initial_sigma_v", {&f.filter.initial_sigma_v, 0, 20}},
                {"coast_after_s", {&f.filter.coast_after_s, 0, 10}},
                {"coast_tau_s", {&f.filter.coast_tau_s, 1e-3, 100}}},
               source);
  read_section(j, "noise",
               {{"tracked_m", {&f.noise.tracked_m, 1e-4, 1}},
                {"inferred_m", {&f.noise.inferred_m, 1e-4, 2}},
                {"per_m2", {&f.noise.per_m2, 0, 1}}},
               source);
  read_section(j, "fusion",
               {{"gate_chi2", {&f.gate_chi2, 0.1, 1e4}},
                {"limb_accel_scale", {&f.limb_accel_scale, 0.01, 1e3}},
                {"distal_accel_scale", {&f.distal_accel_scale, 0.01, 1e3}},
                {"reinit_after_s", {&f.reinit_after_s, 0.0, 10}},
                {"steady_accel_scale", {&f.steady_accel_scale, 1e-3, 1e3}},
                {"manoeuvre_accel_scale", {&f.manoeuvre_accel_scale, 1e-3, 1e3}},
                {"imm_switch_probability", {&f.imm_switch_probability, 1e-4, 0.5}},
                {"bone_constraint", {&f.bone_constraint, 0, 1}},
                {"bone_min_samples", {&bone_min_samples, 1, 1e6}},
                {"bone_iterations", {&bone_iterations, 1, 20}},
                {"bone_learn_samples", {&bone_learn_samples, 1, 1e6}},
                {"gate_floor_m", {&f.gate_floor_m, 0, 1}},
                {"associate_max_m", {&f.associate_max_m, 0.05, 5}},
                {"spawn_exclusion_m", {&f.spawn_exclusion_m, 0, 5}},
                {"max_body_speed_mps", {&f.max_body_speed_mps, 0.1, 20}},
                {"jump_tolerance_m", {&f.jump_tolerance_m, 0, 5}},
                {"min_joints", {&min_joints, 1, 20}},
                {"confirm_hits", {&confirm_hits, 1, 100}},
                {"confirm_window_s", {&f.confirm_window_s, 0.01, 60}},
                {"joint_visible_s", {&f.joint_visible_s, 0.001, 10}},
                {"anchor_after_s", {&f.anchor_after_s, 0.001, 10}},
                {"lost_after_s", {&f.lost_after_s, 0.01, 10}},
                {"implausible_after_s", {&f.implausible_after_s, 0, 10}},
                {"forget_after_s", {&f.forget_after_s, 0.01, 3600}},
                {"max_frame_age_s", {&f.max_frame_age_s, 0.01, 60}},
                {"max_frame_future_s", {&f.max_frame_future_s, 0, 10}},
                {"frozen_after_frames", {&frozen_after_frames, 1, 300}},
                {"frozen_tolerance_m", {&f.frozen_tolerance_m, 0, 0.01}},
                {"frozen_hold_s", {&f.frozen_hold_s, 0, 60}}},
               source);
  f.confirm_hits = static_cast<int>(confirm_hits);
  f.min_joints = static_cast<int>(min_joints);
  f.frozen_after_frames = static_cast<int>(frozen_after_frames);
  f.bone_min_samples = static_cast<int>(bone_min_samples);
  f.bone_iterations = static_cast<int>(bone_iterations);
  f.bone_learn_samples = static_cast<int>(bone_learn_samples);
  SphereModelConfig& s = c.spheres;
  read_section(j, "spheres",
               {{"head_radius_m", {&s.head_radius_m, 0, 1}},
                {"hand_radius_m", {&s.hand_radius_m, 0, 1}},
                {"pad_sigmas", {&s.pad_sigmas, 0, 10}},
                {"max_pad_m", {&s.max_pad_m, 0, 5}},
                {"max_radius_m", {&s.max_radius_m, 0.05, 5}}},
               source);
  std::map<std::string, Field> limbs;
  for (std::size_t b = 0; b < hw::kBoneCount; ++b) limbs[bone_name(b)] = {&s.limb_radius_m[b], 0, 1};
  read_section(j, "limb_radius_m", limbs, source);
  UncertaintyConfig& u = f.uncertainty;
  double window_frames = u.window_frames;
  double min_samples = u.min_samples;
  read_section(j, "uncertainty",
               {{"window_frames", {&window_frames, 1, static_cast<double>(kMaxWindowFrames)}},
                {"min_samples", {&min_samples, 1, 1e6}},
                {"window_s", {&u.window_s, 0.1, 60}}},
               source);
  u.window_frames = static_cast<int>(window_frames);
  u.min_samples = static_cast<int>(min_samples);
  KnockGuardConfig& k = c.calibration_check;
  const json numbers =
      take_flags(j, "calibration_check",
                 {{"enabled", &k.enabled}, {"exclude_knocked", &k.exclude_knocked}}, source);
  double confirm = k.monitor.confirm;
  double min_matches = static_cast<double>(k.monitor.min_matches);
  read_section(numbers, "calibration_check",
               {{"period_s", {&k.period_s, 0.05, 60}},
                {"window_s", {&k.monitor.window_s, 0.5, 60}},
                {"knock_m", {&k.monitor.knock_m, 0.005, 2}},
                {"ratio", {&k.monitor.ratio, 1, 100}},
                {"confirm", {&confirm, 1, 100}},
                {"min_matches", {&min_matches, 1, 1e6}}},
               source);
  k.monitor.confirm = static_cast<int>(confirm);
  k.monitor.min_matches = static_cast<std::size_t>(min_matches);
  if (f.lost_after_s > f.forget_after_s) {
    throw ConfigError(source + ": fusion.lost_after_s must not exceed fusion.forget_after_s");
  }
  return c;
}

TrackerConfig load_tracker_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError("cannot open tracking config " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_tracker_config(ss.str(), path);
}

}  // namespace hybridcell::tracking
