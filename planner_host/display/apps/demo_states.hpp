// The display states the demo cycles through and the browser tests check, built from the
// jet-engine manifest (part poses) and the server's mesh URLs: an instruction with a look-alike
// hint, a wrong-part alarm at control point 1 (paper 6.2, scenario 1), a pose correction at
// control point 2 (scenario 3), a safety stop with a human reaching into the robot's path, a
// finishing step the worker confirms with "Done", and the completed assembly.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "hybridcell/display/display_server.hpp"

namespace hybridcell::display {

struct NamedState {
  std::string name;  // "instruction", "alarm", "pose_correction", "safety_stop"
  DisplayState state;
};

// Throws std::runtime_error when the manifest is unreadable or lacks a part the demo shows.
[[nodiscard]] std::vector<NamedState> demo_states(const std::filesystem::path& manifest,
                                                  const DisplayServer& server);

}  // namespace hybridcell::display
