#include "hybridcell/planning/instructions.hpp"

#include "hybridcell/planning/interchangeable.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace hybridcell::planning {

namespace {

int layer_of(const PlanResult& plan, int part) {
  for (std::size_t l = 0; l < plan.layers.size(); ++l) {
    if (std::find(plan.layers[l].begin(), plan.layers[l].end(), part) != plan.layers[l].end()) {
      return static_cast<int>(l);
    }
  }
  return part == plan.base ? static_cast<int>(plan.layers.size()) : -1;
}

const std::vector<int>* group_of(const std::vector<std::vector<int>>& groups, int part) {
  for (const auto& g : groups) {
    if (std::find(g.begin(), g.end(), part) != g.end()) return &g;
  }
  return nullptr;
}

// "Pick up any of the 4 clips", "... any of the 3 remaining clips", "Pick up the last clip":
// the operator may take any one of interchangeable parts; `placed` of them are in already.
std::string pick_any(const Manifest& m, const std::vector<int>& group, int placed) {
  const auto left = static_cast<int>(group.size()) - placed;
  if (left <= 1) return "Pick up the last " + group_noun(m, group, false);
  return "Pick up any of the " + std::to_string(left) + (placed > 0 ? " remaining " : " ") +
         group_noun(m, group, true);
}

}  // namespace

InstructionSet make_instructions(const Manifest& m, const PlanResult& plan,
                                 const std::vector<int>& sequence,
                                 const InstructionConfig& config) {
  InstructionSet out;
  std::vector<ShapeDescriptor> shapes;
  for (const PartSpec& p : m.parts) shapes.push_back(describe(p.mesh, config.seed));
  const std::vector<LookAlike> pairs =
      find_look_alikes(m, config.look_alike_threshold, config.seed);
  const std::vector<std::vector<int>> groups = interchangeable_groups(m);
  Bounds all;
  for (const PartSpec& p : m.parts) {
    if (!p.in_product) continue;
    const Bounds b = bounds_of(p.mesh, p.pose);
    all.add(b.min);
    all.add(b.max);
  }
  const double spacing =
      config.exploded_spacing_m > 0 ? config.exploded_spacing_m : 0.25 * all.size().maxCoeff();
  const int layers = static_cast<int>(plan.layers.size());
  for (std::size_t pos = 0; pos < sequence.size(); ++pos) {
    const int part = sequence[pos];
    if (part < 0 || part >= static_cast<int>(m.parts.size()) ||
        !m.parts[static_cast<std::size_t>(part)].in_product) {
      throw std::invalid_argument("make_instructions: index " + std::to_string(part) +
                                  " is not a product part");
    }
    const PartSpec& p = m.parts[static_cast<std::size_t>(part)];
    const std::vector<int>* group = group_of(groups, part);
    std::string what = p.name;
    Instruction pick{Actor::kHuman, "Pick up", "Pick up " + p.name, part, false, {}};
    if (group != nullptr) {
      const auto placed =
          std::count_if(sequence.begin(), sequence.begin() + static_cast<std::ptrdiff_t>(pos),
                        [&](int q) { return group_of(groups, q) == group; });
      pick.text = pick_any(m, *group, static_cast<int>(placed));
      what = "the " + group_noun(m, *group, false);
    }
    for (const LookAlike& la : pairs) {
      if (la.a != part && la.b != part) continue;
      const int other = la.a == part ? la.b : la.a;
      if (identical_parts(m, part, other)) continue;  // the same part: no hint tells them apart
      std::string hint = tell_apart(m, part, other, shapes[static_cast<std::size_t>(part)],
                                    shapes[static_cast<std::size_t>(other)]);
      if (!m.parts[static_cast<std::size_t>(other)].in_product)
        hint += " (the " + m.parts[static_cast<std::size_t>(other)].name +
                " is not part of this product)";
      pick.warnings.push_back(hint);
    }
    out.steps.push_back(pick);
    out.steps.push_back(
        {Actor::kHuman, "Place", "Place " + what + " on " + m.table, part, false, {}});
    if (part != plan.base)
      out.steps.push_back(
          {Actor::kRobot, "Assemble", "Robot assembles " + p.name, part, false, {}});
    for (const HumanStep& h : p.human_steps)
      out.steps.push_back({Actor::kHuman, h.verb, h.text, part, true, {}});

    DisplayStep d;
    d.part = part;
    d.target_pose = p.pose;
    d.layer = layer_of(plan, part);
    const RemovalResult& r = plan.removal[static_cast<std::size_t>(part)];
    for (auto it = r.path.rbegin(); it != r.path.rend(); ++it)
      d.insertion_path.push_back(*it * p.pose);
    if (d.insertion_path.size() >= 2) {
      const Eigen::Vector3d last = d.insertion_path.back().translation() -
                                   d.insertion_path[d.insertion_path.size() - 2].translation();
      if (last.norm() > 0) d.insertion_direction = last.normalized();
      const Eigen::Vector3d away = r.path[1].translation() - r.path[0].translation();
      if (away.norm() > 0) d.exploded_offset = away.normalized() * spacing * (layers - d.layer);
    }
    out.display.push_back(d);
  }
  return out;
}

std::string format_text(const InstructionSet& set) {
  std::ostringstream s;
  int n = 0;
  for (const Instruction& i : set.steps) {
    if (i.actor == Actor::kRobot) {
      s << "      [robot] " << i.text << "\n";
      continue;
    }
    s << "(" << ++n << ") " << i.text;
    if (i.robot_waits) s << "  [robot waits]";
    s << "\n";
    for (const std::string& w : i.warnings) s << "      look-alike: " << w << "\n";
  }
  return s.str();
}

std::string exploded_svg(const Manifest& m, const PlanResult& plan, const InstructionSet& set) {
  constexpr double kPanel = 320.0;
  const int panels = static_cast<int>(plan.layers.size()) + 1;
  Bounds world;
  for (const DisplayStep& d : set.display) {
    const Bounds b = bounds_of(m.parts[static_cast<std::size_t>(d.part)].mesh, d.target_pose);
    world.add(b.min);
    world.add(b.max);
    world.add(b.min + d.exploded_offset);
    world.add(b.max + d.exploded_offset);
  }
  const double extent = std::max(world.size().x(), world.size().z()) * 1.1;
  const double scale = (kPanel - 40.0) / std::max(extent, 1e-9);
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << kPanel * panels << "\" height=\""
    << kPanel + 40 << "\" font-family=\"sans-serif\" font-size=\"9\">\n";
  static const char* kColours[] = {"#e6194b", "#3cb44b", "#4363d8", "#f58231",
                                   "#911eb4", "#42d4f4", "#f032e6", "#9a6324",
                                   "#469990", "#808000", "#000075", "#a9a9a9"};
  for (int panel = 0; panel < panels; ++panel) {
    const double ox = panel * kPanel;
    s << "<g><text x=\"" << ox + 10 << "\" y=\"16\" font-size=\"12\">"
      << (panel == 0 ? std::string("assembled") : "layers 1.." + std::to_string(panel) + " out")
      << "</text>\n";
    for (const DisplayStep& d : set.display) {
      const bool out_now = d.layer >= 0 && d.layer < panel;
      const Eigen::Vector3d shift = out_now ? d.exploded_offset : Eigen::Vector3d::Zero();
      const Bounds b = bounds_of(m.parts[static_cast<std::size_t>(d.part)].mesh, d.target_pose);
      const double x0 = ox + 20 + (b.min.x() + shift.x() - world.min.x()) * scale;
      const double x1 = ox + 20 + (b.max.x() + shift.x() - world.min.x()) * scale;
      const double y0 = 30 + kPanel - 20 - (b.max.z() + shift.z() - world.min.z()) * scale;
      const double y1 = 30 + kPanel - 20 - (b.min.z() + shift.z() - world.min.z()) * scale;
      const char* colour = kColours[static_cast<std::size_t>(std::max(d.layer, 0)) % 12];
      s << "<rect x=\"" << x0 << "\" y=\"" << y0 << "\" width=\"" << std::max(x1 - x0, 1.0)
        << "\" height=\"" << std::max(y1 - y0, 1.0) << "\" fill=\"" << colour
        << "\" fill-opacity=\"0.25\" stroke=\"" << colour << "\"/>\n<text x=\"" << x1 + 2
        << "\" y=\"" << 0.5 * (y0 + y1) << "\">" << m.parts[static_cast<std::size_t>(d.part)].name
        << "</text>\n";
    }
    s << "</g>\n";
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace hybridcell::planning
