// The tracker's user-editable settings (default file: config/tracking/tracking.json),
// layered over the defaults in FusionConfig and SphereModelConfig. Every key is optional; an
// unknown key, a wrong type or a value out of its range is an error naming the file and key, so
// a typo never silently falls back to a default. Loading allocates and throws ConfigError.
#pragma once

#include <stdexcept>
#include <string>

#include "hybridcell/tracking/fusion.hpp"
#include "hybridcell/tracking/knock_guard.hpp"
#include "hybridcell/tracking/sphere_model.hpp"

namespace hybridcell::tracking {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrackerConfig {
  FusionConfig fusion;  // its `uncertainty` from the file's "uncertainty" section
  SphereModelConfig spheres;
  KnockGuardConfig calibration_check;  // the running cell's check ("calibration_check")
};

TrackerConfig parse_tracker_config(const std::string& text, const std::string& source);
TrackerConfig load_tracker_config(const std::string& path);

// "HipCenter-Spine" etc., the key of a bone in the config file.
std::string bone_name(std::size_t bone);

}  // namespace hybridcell::tracking
