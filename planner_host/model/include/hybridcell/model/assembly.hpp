// The assembly as the rest of planner_host sees it: its parts with names, assembled poses, the
// finishing steps a human does, and their meshes. Loaded once from the manifest (manifest.hpp)
// and handed on by const reference; plain values, so a const Assembly is safe to read from any
// thread. Units: metres, whatever units the manifest was written in.
#pragma once

#include "hybridcell/model/mesh.hpp"

#include <map>
#include <string>
#include <vector>

namespace hybridcell::model {

struct HumanStep {
  std::string verb;  // "Position", "Attach", "Secure", ...
  std::string text;  // shown to the operator; the robot waits until it is confirmed
};

struct Part {
  std::string name;       // unique within the assembly, not empty
  std::string mesh_file;  // as written in the manifest
  std::string mesh_path;  // mesh_file resolved against the manifest's folder
  Eigen::Isometry3d pose{Eigen::Isometry3d::Identity()};  // assembled pose, m
  bool in_product{true};                                  // false: a bin look-alike, never planned
  std::map<std::string, std::string> features;  // human-visible traits, e.g. blades -> "12"
  std::vector<HumanStep> human_steps;           // finishing steps after the robot places the part
  // Who holds the part in place until it is fastened, when it does not rest stably on the parts
  // below it: "fixture" or "human"; empty: it must be supported (planning/support.hpp).
  std::string held;
  std::string
      symmetry;  // as written, e.g. "cyclic:12:0,0,1:flip"; empty: not stated (parts parses it)
  Mesh mesh;     // m, part frame
};

// Settings the manifest carries for the assembly planner (planning::config_from reads them).
struct PlanningSettings {
  unsigned seed{1};
  double time_budget_s{120.0};  // whole planning run
  double test_budget_s{0.3};    // one OMPL removal query (each of the two stages)
  int initial_k{3};             // k-means clusters to start with
};

struct Assembly {
  std::string source;  // the manifest file it was loaded from; empty for a generated assembly
  std::string name;
  std::string units{"m"};  // as the manifest declared them ("m" or "mm"); values here are in m
  std::string base;        // empty: largest part by volume
  std::string table{"ASSEMBLY TABLE"};
  double contact_tolerance_m{0.0005};       // touching within this is not colliding
  double step_m{0.002};                     // collision-check resolution along paths
  Eigen::Vector3d gravity{0.0, 0.0, -1.0};  // unit, world (table) frame
  PlanningSettings planning;
  std::vector<Part> parts;  // in manifest order

  // Index of a part by exact name, or -1. Cost O(parts).
  [[nodiscard]] int find(const std::string& part_name) const;
};

}  // namespace hybridcell::model
