// plan_assembly <manifest.json> [--json] [--svg FILE] [--quiet] [--strict]
// Prints the precedence constraints, the disassembly layers, the default sequence with its
// alternatives, the exploration matrix and the instructions; --json prints one JSON object.
// Geometry findings (open or inside-out meshes, zero volume, degenerate triangles, implausible
// size for the units, overlap or containment in the assembled pose, unsupported parts) are
// listed in both forms; errors refuse the plan, and so do warnings with --strict.
// Progress goes to stderr. Exit: 0 complete, 3 planning incomplete (parts UNKNOWN),
// 1 bad input (message names the problem; refused geometry too), 2 usage.
#include "hybridcell/planning/instructions.hpp"
#include "hybridcell/planning/precedence.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iostream>

using namespace hybridcell::planning;

namespace {

nlohmann::ordered_json pose_json(const Eigen::Isometry3d& p) {
  const Eigen::Quaterniond q(p.rotation());
  return {{"position_m", {p.translation().x(), p.translation().y(), p.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

const char* status_name(PlanStatus s) {
  switch (s) {
    case PlanStatus::kComplete:
      return "complete";
    case PlanStatus::kUnknown:
      return "unknown";
    case PlanStatus::kInvalidGeometry:
      return "invalid geometry";
  }
  return "?";
}

int exit_code(PlanStatus s) {
  return s == PlanStatus::kComplete ? 0 : s == PlanStatus::kUnknown ? 3 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  std::string svg;
  bool json = false;
  bool quiet = false;
  bool strict = false;
  const char* const usage =
      "usage: plan_assembly <manifest.json> [--json] [--svg FILE] [--quiet] [--strict]\n";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--strict") {
      strict = true;
    } else if (a == "--svg" && i + 1 < argc) {
      svg = argv[++i];
    } else if (path.empty() && a.rfind("--", 0) != 0) {
      path = a;
    } else {
      std::cerr << usage;
      return 2;
    }
  }
  if (path.empty()) {
    std::cerr << usage;
    return 2;
  }
  Manifest m;
  try {
    m = load_manifest(path);
  } catch (const std::exception& e) {
    std::cerr << "plan_assembly: " << e.what() << "\n";
    return 1;
  }
  std::unique_ptr<Planner> planner;
  try {
    PlannerConfig config = config_from(m);
    config.strict_geometry = strict;
    planner = std::make_unique<Planner>(m, config);
  } catch (const std::exception& e) {
    std::cerr << "plan_assembly: " << e.what() << "\n";
    return 1;
  }
  auto last = std::chrono::steady_clock::now() - std::chrono::seconds(1);
  const PlanResult r = planner->plan([&](const Progress& p) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet || now - last < std::chrono::milliseconds(500)) return;
    last = now;
    std::cerr << "plan_assembly: " << p.phase << " k=" << p.k << " layer=" << p.layer + 1
              << " sets tried=" << p.sets_tried << " elapsed=" << p.elapsed_s
              << " s budget left=" << p.budget_left_s << " s\n";
  });
  const auto name = [&](int i) { return m.parts[static_cast<std::size_t>(i)].name; };
  std::vector<int> sequence = {r.base};
  for (int p : lowest_first_order(r.parts, r.before)) sequence.push_back(p);
  std::unique_ptr<FeasibilityOracle> oracle;
  if (r.status == PlanStatus::kComplete && m.parts.size() <= 64) {
    PartMask product = 0;
    for (std::size_t i = 0; i < m.parts.size(); ++i) {
      if (m.parts[i].in_product) product |= bit(static_cast<int>(i));
    }
    oracle =
        std::make_unique<FeasibilityOracle>(static_cast<int>(m.parts.size()), r.before, product);
  }
  InstructionSet steps;
  if (r.status == PlanStatus::kComplete) steps = make_instructions(m, r, sequence, {});
  if (!svg.empty() && r.status == PlanStatus::kComplete) {
    std::ofstream out(svg);
    out << exploded_svg(m, r, steps);
    if (!out) std::cerr << "plan_assembly: cannot write " << svg << "\n";
  }
  const auto reduced = transitive_reduction(r.before);
  if (json) {
    nlohmann::ordered_json j;
    j["manifest"] = path;
    j["status"] = status_name(r.status);
    j["message"] = r.message;
    j["base"] = name(r.base);
    j["k"] = r.k_used;
    j["layers"] = nlohmann::ordered_json::array();
    for (const auto& layer : r.layers) {
      auto l = nlohmann::ordered_json::array();
      for (int p : layer) l.push_back(name(p));
      j["layers"].push_back(l);
    }
    j["constraints"] = nlohmann::ordered_json::array();
    for (const auto& [a, b] : reduced)
      j["constraints"].push_back({{"before", name(a)}, {"after", name(b)}});
    j["unknown"] = nlohmann::ordered_json::array();
    for (int p : r.unknown) j["unknown"].push_back(name(p));
    j["unknown_reasons"] = nlohmann::ordered_json::object();
    for (int p : r.unknown)
      j["unknown_reasons"][name(p)] = r.removal[static_cast<std::size_t>(p)].note;
    // Per removal test: which stage found the part's path (issue 23).
    j["removal"] = nlohmann::ordered_json::array();
    for (int p : r.parts) {
      const RemovalResult& rem = r.removal[static_cast<std::size_t>(p)];
      j["removal"].push_back({{"part", name(p)},
                              {"found_by", to_string(rem.method)},
                              {"waypoints", rem.path.size()},
                              {"raw_waypoints", rem.raw_waypoints},
                              {"rotation_deg", path_rotation_deg(rem.path)},
                              {"search_s", rem.search_s}});
    }
    j["geometry"] = nlohmann::ordered_json::array();
    for (const GeometryIssue& g : r.issues) {
      j["geometry"].push_back({{"severity", hybridcell::model::to_string(g.severity)},
                               {"kind", g.kind},
                               {"part", g.part},
                               {"file", g.file},
                               {"message", g.message}});
    }
    j["rests_on"] = nlohmann::ordered_json::array();
    for (std::size_t i = 0; i < r.rests_on.size(); ++i) {
      if (!m.parts[i].in_product || static_cast<int>(i) == r.base) continue;
      auto on = nlohmann::ordered_json::array();
      for (int s : r.rests_on[i]) on.push_back(name(s));
      j["rests_on"].push_back({{"part", m.parts[i].name}, {"on", on}, {"held", m.parts[i].held}});
    }
    if (r.status == PlanStatus::kComplete) {
      j["sequence"] = nlohmann::ordered_json::array();
      for (int p : sequence) j["sequence"].push_back(name(p));
      if (oracle) {
        j["alternatives"] = oracle->count_sequences();
        // The oracle's tables for the cell: bit i of a mask is manifest part i.
        auto preds = nlohmann::ordered_json::array();
        for (int i = 0; i < oracle->size(); ++i) preds.push_back(oracle->predecessors(i));
        j["oracle"] = {{"product_mask", oracle->product()}, {"predecessor_masks", preds}};
      }
      j["instructions"] = nlohmann::ordered_json::array();
      for (const Instruction& i : steps.steps) {
        j["instructions"].push_back({{"actor", i.actor == Actor::kHuman ? "human" : "robot"},
                                     {"verb", i.verb},
                                     {"text", i.text},
                                     {"part", name(i.part)},
                                     {"robot_waits", i.robot_waits},
                                     {"warnings", i.warnings}});
      }
      j["display"] = nlohmann::ordered_json::array();
      for (const DisplayStep& d : steps.display) {
        auto pathj = nlohmann::ordered_json::array();
        for (const auto& p : d.insertion_path) pathj.push_back(pose_json(p));
        j["display"].push_back(
            {{"part", name(d.part)},
             {"layer", d.layer},
             {"target", pose_json(d.target_pose)},
             {"insertion_direction",
              {d.insertion_direction.x(), d.insertion_direction.y(), d.insertion_direction.z()}},
             {"insertion_path", pathj},
             {"exploded_offset_m",
              {d.exploded_offset.x(), d.exploded_offset.y(), d.exploded_offset.z()}}});
      }
    }
    j["timing_s"] = {
        {"layers", r.layers_s}, {"recursion", r.recursion_s}, {"refinement", r.refine_s}};
    std::cout << j.dump() << "\n";
    return exit_code(r.status);
  }
  if (!r.issues.empty()) {
    std::cout << "geometry:\n";
    for (const GeometryIssue& g : r.issues)
      std::cout << "  " << hybridcell::model::to_string(g.severity) << ": " << g.message << "\n";
    std::cout << "\n";
  }
  if (r.status == PlanStatus::kInvalidGeometry) {
    std::cerr << "plan_assembly: " << r.message << "\n";
    return 1;
  }
  std::cout << "assembly: " << m.name << "\nbase: " << name(r.base) << "\nstatus: " << r.message
            << " (k = " << r.k_used << ", " << r.removal_tests
            << " removal tests)\n\nprecedence constraints (a before b, implied ones omitted):\n";
  for (const auto& [a, b] : reduced) std::cout << "  " << name(a) << " -> " << name(b) << "\n";
  std::cout << "\ndisassembly layers (1 = removed first):\n";
  for (std::size_t l = 0; l < r.layers.size(); ++l) {
    std::cout << "  " << l + 1 << ":";
    for (int p : r.layers[l]) std::cout << " [" << name(p) << "]";
    std::cout << "\n";
  }
  if (r.status != PlanStatus::kComplete) {
    std::cout << "\nUNKNOWN (no removal path found in the budget; not proven impossible):\n";
    for (int p : r.unknown)
      std::cout << "  " << name(p) << ": " << r.removal[static_cast<std::size_t>(p)].note << "\n";
    return 3;
  }
  std::cout << "\nremoval paths (found by):\n";
  for (int p : r.parts) {
    const RemovalResult& rem = r.removal[static_cast<std::size_t>(p)];
    std::cout << "  " << name(p) << ": " << to_string(rem.method);
    if (rem.raw_waypoints > 0)
      std::cout << " in " << rem.search_s << " s, " << rem.raw_waypoints
                << " waypoints simplified to " << rem.path.size() << ", "
                << path_rotation_deg(rem.path) << " deg of rotation";
    std::cout << "\n";
  }
  std::cout << "\ndefault sequence:\n";
  for (std::size_t i = 0; i < sequence.size(); ++i)
    std::cout << "  (" << i + 1 << ") " << name(sequence[i]) << "\n";
  if (oracle) {
    std::cout << "\nfeasible sequences: " << oracle->count_sequences() << "; first alternatives:\n";
    int shown = 0;
    for (const auto& alt : oracle->enumerate_sequences(6)) {
      if (alt == sequence || shown == 5) continue;
      ++shown;
      std::cout << "  ";
      for (int p : alt) std::cout << name(p) << (p == alt.back() ? "\n" : ", ");
    }
    std::cout << "\nexploration matrix (row: after step; # in, + may go in now, . not yet):\n";
    PartMask s = 0;
    for (std::size_t i = 0; i < sequence.size(); ++i) {
      s |= bit(sequence[i]);
      std::cout << "  " << (i + 1 < 10 ? " " : "") << i + 1 << " ";
      for (int p : sequence)
        std::cout << ((s & bit(p)) ? '#' : oracle->may_insert(s, p) ? '+' : '.');
      std::cout << "  " << name(sequence[i]) << "\n";
    }
  }
  std::cout << "\ninstructions:\n" << format_text(steps);
  return 0;
}
