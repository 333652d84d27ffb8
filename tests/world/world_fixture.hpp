// Shared by the world suites: the shipped cell configuration, loaded once per process (the
// manifest's symmetry detection costs seconds).
#pragma once

#include <string>

#include "hybridcell/world/world_config.hpp"

namespace hybridcell::world::test {

inline const WorldConfig& shipped_config() {
  static const WorldConfig config = load_world_config(std::string(HC_SOURCE_DIR) + "/config/cell/jet_engine_sim.json");
  return config;
}

}  // namespace hybridcell::world::test
