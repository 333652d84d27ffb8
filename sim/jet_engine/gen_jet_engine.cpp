// gen_jet_engine [out_dir]: writes <out_dir>/manifest.json and <out_dir>/meshes/*.stl
// (default out_dir: data/jet_engine). Exit code 0 on success, 1 with a message otherwise.
// The planning manifest has no symmetry field, so each part's "symmetry" key (read by
// planner_host/parts, ignored by planning) is added to the written JSON afterwards.
#include "jet_engine.hpp"

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : "data/jet_engine";
  try {
    std::filesystem::create_directories(dir / "meshes");
    const hybridcell::planning::Manifest m = hybridcell::sim::make_jet_engine();
    for (const auto& p : m.parts) {
      std::string error;
      if (!hybridcell::planning::write_stl(p.mesh, (dir / p.mesh_file).string(), error)) {
        std::cerr << "gen_jet_engine: " << error << "\n";
        return 1;
      }
    }
    const std::string manifest = (dir / "manifest.json").string();
    hybridcell::planning::save_manifest(m, manifest);
    nlohmann::ordered_json j;
    {
      std::ifstream in(manifest);
      j = nlohmann::ordered_json::parse(in);
    }
    const auto symmetries = hybridcell::sim::jet_engine_symmetries();
    for (auto& jp : j["parts"]) {
      const auto it = symmetries.find(jp["name"].get<std::string>());
      if (it != symmetries.end()) jp["symmetry"] = it->second;
    }
    std::ofstream out(manifest);
    out << j.dump(2) << "\n";
    if (!out) {
      std::cerr << "gen_jet_engine: cannot write " << manifest << "\n";
      return 1;
    }
    std::cout << "gen_jet_engine: wrote " << m.parts.size() << " parts to " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "gen_jet_engine: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
