#include "jet_engine.hpp"

#include <cctype>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace hybridcell::sim {

using planning::Mesh;
using planning::PartSpec;

namespace {

constexpr int kSegments = 48;
constexpr double kPitch = 35.0 * std::numbers::pi / 180.0;

std::string file_name(const std::string& name) {
  std::string s = "meshes/";
  for (char c : name)
    s += c == ' ' ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s + ".stl";
}

PartSpec part(const std::string& name, Mesh mesh, double z, bool in_product = true) {
  PartSpec p;
  p.name = name;
  p.mesh_file = file_name(name);
  p.mesh = std::move(mesh);
  p.pose = Eigen::Isometry3d::Identity();
  p.pose.translate(Eigen::Vector3d(0.0, 0.0, z));
  p.in_product = in_product;
  return p;
}

Mesh tube(double ri, double ro, double z0, double z1) {
  return planning::make_tube(ri, ro, z0, z1, kSegments);
}

// Compressor disc: bore 32 mm radius (the front shaft's 30 mm collar passes), hub to 50 mm,
// blades to 130 mm; all three compressors share this profile and differ in blade count only.
Mesh compressor(int blades, double phase) {
  Mesh m = tube(0.032, 0.05, 0.0, 0.02);
  m.append(planning::make_blades(blades, 0.0495, 0.13, 0.004, 0.012, 0.01, kPitch, phase));
  return m;
}

}  // namespace

planning::Manifest make_jet_engine() {
  planning::Manifest m;
  m.name = "simplified jet engine (Kaipa et al. 2018, Fig. 2)";
  m.base = "FRONT SHROUD SAFETY";
  m.contact_tolerance_m = 0.0005;
  m.step_m = 0.002;
  m.planning.initial_k = 3;

  // Front guard on the table: a plate with a rim that holds the fan and, above a ledge, the
  // shroud laterally (so the shroud can only drop in from above, before the compressors).
  Mesh fss = tube(0.012, 0.20, 0.0, 0.02);
  fss.append(tube(0.185, 0.20, 0.02, 0.12));
  fss.append(tube(0.178, 0.185, 0.09, 0.10));
  m.parts.push_back(part("FRONT SHROUD SAFETY", fss, 0.0));

  Mesh fan = tube(0.016, 0.045, 0.0, 0.04);
  fan.append(planning::make_blades(8, 0.0445, 0.175, 0.006, 0.02, 0.02, kPitch, 0.0));
  m.parts.push_back(part("MAIN FAN", fan, 0.02));

  // Ring over the fan blades plus a spoked hub that carries the front shaft's collar.
  Mesh shroud = tube(0.10, 0.183, 0.0, 0.02);
  shroud.append(tube(0.016, 0.05, 0.0, 0.02));
  shroud.append(planning::make_blades(4, 0.0495, 0.1005, 0.01, 0.02, 0.01, 0.0, 0.0));
  m.parts.push_back(part("SHROUD", shroud, 0.10));

  // Shaft r 14 mm, z 0.025..0.30 (world); collar r 30 mm rests on the shroud hub at z 0.12.
  Mesh front_shaft = tube(0.0, 0.014, 0.0, 0.275);
  front_shaft.append(tube(0.0, 0.03, 0.095, 0.105));
  m.parts.push_back(part("FRONT SHAFT", front_shaft, 0.025));

  m.parts.push_back(part("FIRST COMPRESSOR", compressor(12, 0.0), 0.12));
  m.parts.push_back(part("SECOND COMPRESSOR", compressor(14, 0.1), 0.14));
  m.parts[4].features["blades"] = "12";
  m.parts[5].features["blades"] = "14";

  // Sleeve over the front shaft's end; its flange clamps the second compressor.
  Mesh rear_shaft = tube(0.015, 0.045, 0.0, 0.01);
  rear_shaft.append(tube(0.015, 0.025, 0.01, 0.20));
  m.parts.push_back(part("REAR SHAFT", rear_shaft, 0.16));

  // Casing around both compressors, closed at the rear by a plate the rear shaft passes.
  Mesh shell = tube(0.14, 0.15, 0.0, 0.18);
  shell.append(tube(0.03, 0.15, 0.18, 0.19));
  m.parts.push_back(part("SHELL", shell, 0.12));

  Mesh bearing = tube(0.026, 0.04, 0.0, 0.02);
  bearing.append(tube(0.05, 0.06, 0.0, 0.02));
  bearing.append(planning::make_blades(8, 0.0395, 0.0505, 0.006, 0.014, 0.01, 0.0, 0.0));
  m.parts.push_back(part("REAR BEARING", bearing, 0.31));
  m.parts.back().human_steps.push_back({"Secure", "Secure REAR BEARING on the REAR SHAFT by hand"});

  Mesh turbine = tube(0.026, 0.05, 0.0, 0.02);
  turbine.append(planning::make_blades(16, 0.0495, 0.12, 0.004, 0.012, 0.01, -kPitch, 0.0));
  m.parts.push_back(part("EXHAUST TURBINE", turbine, 0.33));
  m.parts.back().features["blades"] = "16";

  // Cap on the rear shaft's end with a skirt around the turbine blades.
  Mesh cover = tube(0.0, 0.13, 0.0, 0.01);
  cover.append(tube(0.125, 0.13, -0.03, 0.0));
  m.parts.push_back(part("COVER", cover, 0.36));

  // In the bin, 0.5 m beside the product (its pose only places it for display).
  PartSpec third = part("THIRD COMPRESSOR", compressor(13, 0.0), 0.0, false);
  third.pose.translate(Eigen::Vector3d(0.5, 0.0, 0.0));
  third.features["blades"] = "13";
  m.parts.push_back(third);
  return m;
}

std::map<std::string, std::string> jet_engine_symmetries() {
  // Kept next to make_jet_engine so a change of blade count or hub height is seen here too;
  // tests/parts checks every entry against the generated meshes.
  const auto cyclic = [](int n, bool flip) { return "cyclic:" + std::to_string(n) + ":0,0,1" + (flip ? ":flip" : ""); };
  return {
      {"FRONT SHROUD SAFETY", "continuous:0,0,1"},  // plate with a rim on one side: no flip
      {"MAIN FAN", cyclic(8, true)},                // hub 0..40 mm, blades centred at 20 mm
      {"SHROUD", cyclic(4, true)},                  // 4 flat spokes at the rings' mid-height
      {"FRONT SHAFT", "continuous:0,0,1"},          // collar off the shaft's middle: no flip
      {"FIRST COMPRESSOR", cyclic(12, true)},
      {"SECOND COMPRESSOR", cyclic(14, true)},
      {"REAR SHAFT", "continuous:0,0,1"},           // flange at one end
      {"SHELL", "continuous:0,0,1"},                // closed at one end
      {"REAR BEARING", cyclic(8, true)},            // 8 flat spokes between two rings
      {"EXHAUST TURBINE", cyclic(16, true)},
      {"COVER", "continuous:0,0,1"},                // cap with a skirt on one side
      {"THIRD COMPRESSOR", cyclic(13, true)},
  };
}

void save_jet_engine_manifest(const planning::Manifest& m, const std::string& path) {
  planning::save_manifest(m, path);
  nlohmann::ordered_json j;
  {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read back " + path);
    j = nlohmann::ordered_json::parse(in);
  }
  const auto symmetries = jet_engine_symmetries();
  for (auto& jp : j["parts"]) {
    const auto it = symmetries.find(jp["name"].get<std::string>());
    if (it != symmetries.end()) jp["symmetry"] = it->second;
  }
  std::ofstream out(path);
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace hybridcell::sim
