// The assembly manifest as the planner sees it: the assembly model's types (hybridcell/model,
// loaded once by model::load_assembly) under planning's names, and ManifestError, which the
// planner throws for an assembly it cannot plan. The file format is in
// hybridcell/model/manifest.hpp.
#pragma once

#include "hybridcell/model/manifest.hpp"
#include "hybridcell/planning/mesh.hpp"

#include <stdexcept>
#include <string>

namespace hybridcell::planning {

using HumanStep = model::HumanStep;
using PartSpec = model::Part;
using PlanningSettings = model::PlanningSettings;

// model::Assembly under planning's name; it adds nothing. A struct rather than an alias because
// other headers forward-declare planning::Manifest (cell_plan.hpp).
struct Manifest : model::Assembly {};

class ManifestError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// For callers that configure by exception (apps, tools, tests): model::load_assembly, whose
// error text (file, part, problem) becomes a ManifestError.
[[nodiscard]] Manifest load_manifest(const std::string& path);

// model::save_assembly; throws ManifestError on I/O failure.
void save_manifest(const Manifest& manifest, const std::string& path);

}  // namespace hybridcell::planning
