#include "hybridcell/planning/manifest.hpp"

namespace hybridcell::planning {

Manifest load_manifest(const std::string& path) {
  Manifest m;
  std::string error;
  if (!model::load_assembly(path, &m, &error)) throw ManifestError(error);
  return m;
}

void save_manifest(const Manifest& manifest, const std::string& path) {
  std::string error;
  if (!model::save_assembly(manifest, path, &error)) throw ManifestError(error);
}

}  // namespace hybridcell::planning
