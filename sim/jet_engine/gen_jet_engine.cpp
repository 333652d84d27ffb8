// gen_jet_engine [out_dir]: writes <out_dir>/manifest.json and <out_dir>/meshes/*.stl
// (default out_dir: data/jet_engine). Exit code 0 on success, 1 with a message otherwise.
#include "jet_engine.hpp"

#include <filesystem>
#include <iostream>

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
    hybridcell::sim::save_jet_engine_manifest(m, (dir / "manifest.json").string());
    std::cout << "gen_jet_engine: wrote " << m.parts.size() << " parts to " << dir.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "gen_jet_engine: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
