// identify_part: how a user checks a part set against a scan.
//   identify_part --manifest data/jet_engine/manifest.json --scan scene.pcd
//   identify_part --mesh a.stl --mesh b.stl [--unit-scale 0.001] --scan scene.ply
// Options: --parts "NAME,NAME" (restrict candidates), --samples N (model points, default 6000),
// --threshold-cm2 X (default 0.09), --range M (camera to parts, m: sizes the segmentation's
// plane band, voxel and cluster gap for that range; default: sized for ~1 m), --voxel-m X,
// --seed N. Prints one JSON object per run on stdout
// with one entry per cluster; errors go to stderr with exit status 2.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/scan_io.hpp"
#include "hybridcell/parts/segmentation.hpp"

namespace {

using namespace hybridcell::parts;

int fail(const std::string& msg) {
  std::cerr << "identify_part: " << msg << "\n";
  return 2;
}

bool to_number(const std::string& s, double& out) {
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && std::isfinite(out);
}

nlohmann::json pose_json(const Similarity& p) {
  const Eigen::Quaterniond q(p.rotation);
  return {{"position_m", {p.translation.x(), p.translation.y(), p.translation.z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"scale", p.scale}};
}

int run(int argc, char** argv) {
  std::string manifest, scan_path, parts_arg;
  std::vector<std::string> meshes;
  double unit_scale = 1.0, threshold_cm2 = 0.09, samples = 6000, voxel = -1, seed = 7, range = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    auto number = [&](double& out) {
      std::string s;
      return value(s) && to_number(s, out);
    };
    bool ok = true;
    if (a == "--manifest") ok = value(manifest);
    else if (a == "--scan") ok = value(scan_path);
    else if (a == "--parts") ok = value(parts_arg);
    else if (a == "--mesh") { std::string m; ok = value(m); meshes.push_back(m); }
    else if (a == "--unit-scale") ok = number(unit_scale) && unit_scale > 0;
    else if (a == "--threshold-cm2") ok = number(threshold_cm2) && threshold_cm2 > 0;
    else if (a == "--samples") ok = number(samples) && samples >= 100 && samples <= 1e6;
    else if (a == "--range") ok = number(range) && range >= 0.4 && range <= 4.0;  // the Kinect's range
    else if (a == "--voxel-m") ok = number(voxel) && voxel >= 0 && voxel < 0.1;
    else if (a == "--seed") ok = number(seed) && seed >= 0;
    else if (a == "--help" || a == "-h") {
      std::cout << "usage: identify_part (--manifest FILE | --mesh FILE...) --scan FILE.pcd|.ply [options]\n";
      return 0;
    } else return fail("unknown argument " + a);
    if (!ok) return fail("missing or invalid value for " + a);
  }
  if (scan_path.empty()) return fail("--scan FILE is required");
  if (manifest.empty() == meshes.empty()) return fail("give exactly one of --manifest or --mesh");

  const PartSet set = manifest.empty() ? load_mesh_list(meshes, unit_scale) : load_manifest(manifest);
  if (!set.ok()) return fail(set.error);
  std::vector<std::string> names;
  std::stringstream ss(parts_arg);
  for (std::string n; std::getline(ss, n, ',');)
    if (!n.empty()) names.push_back(n);
  const ModelBuild models = build_models(set, names, static_cast<std::size_t>(samples));
  if (!models.error.empty()) return fail(models.error);

  const ScanFile scan = load_scan(scan_path);
  if (!scan.ok()) return fail(scan.error);
  SegmentationConfig seg_cfg = range > 0 ? segmentation_for_range(range) : SegmentationConfig{};
  if (voxel >= 0) seg_cfg.voxel_leaf_m = voxel;
  const Segmentation seg = segment_scene(scan.points, scan.sensor_origin, seg_cfg);
  if (!seg.ok()) return fail(scan_path + ": " + seg.error);

  IdentifyConfig id_cfg;
  id_cfg.accept_mse_m2 = threshold_cm2 * 1e-4;
  id_cfg.weopa.seed = static_cast<std::uint64_t>(seed);
  nlohmann::json out = {{"scan", scan_path},
                        {"points", scan.points.size()},
                        {"dropped_non_finite", scan.dropped_non_finite},
                        {"candidates", models.models.size()},
                        {"threshold_cm2", threshold_cm2},
                        {"table_plane", {seg.plane[0], seg.plane[1], seg.plane[2], seg.plane[3]}},
                        {"clusters", nlohmann::json::array()}};
  for (std::size_t i = 0; i < seg.clusters.size(); ++i) {
    const Identification id = identify_cluster(seg.clusters[i], scan.sensor_origin, models.models, id_cfg);
    const Eigen::Vector3d c = centroid(seg.clusters[i]);
    nlohmann::json j = {{"cluster", i},
                        {"points", seg.clusters[i].size()},
                        {"centroid_m", {c.x(), c.y(), c.z()}},
                        {"part", id.part},
                        {"known", id.known},
                        {"reason", id.reason},
                        {"margin", id.margin}};
    if (const std::string hint = units_hint(seg.clusters[i], set); !hint.empty()) {
      j["units_warning"] = hint;
      std::cerr << "identify_part: warning: " << scan_path << ": cluster " << i << ": " << hint
                << "\n";
    }
    if (!id.ranking.empty()) {
      const CandidateScore& b = id.ranking.front();
      j["best"] = b.name;
      j["mse_cm2"] = b.mse_m2 * 1e4;
      j["misfit_cm2"] = b.misfit_m2 * 1e4;
      j["scale"] = b.scale;
      j["scale_flag"] = b.scale_flag;
      j["pose"] = pose_json(b.pose);
      if (id.ranking.size() > 1) {
        j["runner_up"] = id.ranking[1].name;
        j["runner_up_mse_cm2"] = id.ranking[1].mse_m2 * 1e4;
      }
      nlohmann::json all = nlohmann::json::array();
      for (const auto& r : id.ranking)
        all.push_back({{"part", r.name}, {"mse_cm2", r.mse_m2 * 1e4}, {"scale", r.scale}, {"scale_flag", r.scale_flag}});
      j["ranking"] = all;
    }
    out["clusters"].push_back(j);
  }
  std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // Whatever escapes (an allocation failure, the JSON of a bad string) ends with its message
  // and fail()'s exit code, never an unexplained abort.
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    return fail(e.what());
  } catch (...) {
    return fail("unknown error");
  }
}
