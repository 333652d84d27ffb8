#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "hybridcell/cell/cell_config.hpp"
#include "hybridcell/cell/cell_plan.hpp"
#include "hybridcell/planning/instructions.hpp"

namespace hybridcell::cell {
namespace {

display::Pose to_pose(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.rotation());
  display::Pose p;
  p.position_m = {t.translation().x(), t.translation().y(), t.translation().z()};
  p.quaternion_wxyz = {q.w(), q.x(), q.y(), q.z()};
  return p;
}

// Lowest z of the mesh under `pose` (m).
double lowest(const planning::Mesh& mesh, const Eigen::Isometry3d& pose) {
  double z = 1e9;
  for (const auto& v : mesh.vertices) z = std::min(z, (pose * v).z());
  return mesh.vertices.empty() ? 0.0 : z;
}

// The look-alike hints name the other part by its full name or, for parts sharing the last word
// ("the SECOND 14" for SECOND COMPRESSOR), by its first word.
std::vector<std::string> look_alikes_in(const std::vector<std::string>& hints, const planning::Manifest& m,
                                        const std::string& self) {
  std::vector<std::string> out;
  for (const auto& q : m.parts) {
    if (q.name == self) continue;
    const std::string first = q.name.substr(0, q.name.find(' '));
    const auto last_word = [](const std::string& s) { return s.substr(s.rfind(' ') + 1); };
    for (const auto& h : hints) {
      const bool full = h.find("the " + q.name) != std::string::npos;
      const bool short_form = last_word(q.name) == last_word(self) && first != q.name &&
                              h.find("the " + first + " ") != std::string::npos;
      if (full || short_form) {
        out.push_back(q.name);
        break;
      }
    }
  }
  return out;
}

}  // namespace

CellPlan make_cell_plan(const planning::Manifest& manifest, const planning::PlanResult& plan,
                        const planning::InstructionSet& instructions, const std::vector<int>& sequence,
                        const CellConfig& config) {
  if (plan.status != planning::PlanStatus::kComplete || plan.base < 0) {
    throw std::invalid_argument("the assembly plan is incomplete: " + plan.message);
  }
  const auto& base = manifest.parts[static_cast<std::size_t>(plan.base)];
  Eigen::Isometry3d fixture = Eigen::Isometry3d::Identity();
  fixture.rotate(Eigen::AngleAxisd(config.fixture_yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()));
  fixture.pretranslate(config.fixture_m);
  fixture.pretranslate(Eigen::Vector3d(0, 0, config.fixture_m.z() - lowest(base.mesh, fixture * base.pose)));

  CellPlan out;
  out.base = plan.base;
  out.before = plan.before;
  out.sequence = sequence;
  for (std::size_t i = 0; i < manifest.parts.size(); ++i) {
    const auto& spec = manifest.parts[i];
    PartInfo p;
    p.name = spec.name;
    p.in_product = spec.in_product;
    for (const auto& h : spec.human_steps) p.finishing.push_back(h.text);
    Eigen::Isometry3d target = fixture * spec.pose;
    for (const auto& s : instructions.steps) {
      if (s.part == static_cast<int>(i) && !s.warnings.empty()) p.pick_warnings = s.warnings;
    }
    for (const auto& d : instructions.display) {
      if (d.part != static_cast<int>(i)) continue;
      target = fixture * d.target_pose;
      for (const auto& w : d.insertion_path) {
        const Eigen::Vector3d t = (fixture * w).translation();
        p.insertion_path_m.push_back({t.x(), t.y(), t.z()});
      }
      const Eigen::Vector3d off = fixture.rotation() * d.exploded_offset;
      p.exploded_offset_m = {off.x(), off.y(), off.z()};
    }
    p.look_alikes = look_alikes_in(p.pick_warnings, manifest, spec.name);
    p.target = to_pose(target);
    Eigen::Isometry3d intake = Eigen::Isometry3d::Identity();
    intake.linear() = target.rotation();
    intake.translation() = config.cp2.anchor_m;
    intake.pretranslate(Eigen::Vector3d(0, 0, config.cp2.anchor_m.z() - lowest(spec.mesh, intake)));
    p.intake = to_pose(intake);
    out.parts.push_back(std::move(p));
  }
  return out;
}

}  // namespace hybridcell::cell
