#include "bench_general.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>

#include "bench_scenes.hpp"
#include "hybridcell/parts/feature_baseline.hpp"
#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/parts/segmentation.hpp"

namespace hybridcell::bench {
namespace {

using namespace hybridcell::parts;

struct SetEntry {
  std::string name, half, family;
};

double cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// One method's outcomes on one range. pose_ok counts correct identifications with the pose
// within 5 deg / 1 cm modulo the model's symmetry; wrong_known: "known" with a wrong part or pose.
struct Outcome {
  int n = 0, correct = 0, pose_ok = 0, wrong_known = 0, known = 0;
  std::vector<double> cpu;
  std::map<std::string, std::map<std::string, int>> confusion;
  void add(const std::string& truth, const Identification& id, bool pose, double ms) {
    ++n;
    const bool right = id.part == truth;
    correct += right ? 1 : 0;
    pose_ok += right && pose ? 1 : 0;
    known += id.known ? 1 : 0;
    wrong_known += id.known && !(right && pose) ? 1 : 0;
    cpu.push_back(ms);
    ++confusion[truth][id.part];
  }
  [[nodiscard]] double id_acc() const { return n ? static_cast<double>(correct) / n : 0.0; }
  [[nodiscard]] double pose_acc() const {
    return correct ? static_cast<double>(pose_ok) / correct : 0.0;
  }
};

// The best candidate's pose error, degrees and mm, modulo the symmetry; {inf, inf} without one.
std::pair<double, double> pose_error(const Identification& id, const Similarity& truth,
                                     const Symmetry& sym) {
  if (id.ranking.empty()) return {HUGE_VAL, HUGE_VAL};
  const Similarity& est = id.ranking.front().pose;
  return {rotation_error_rad(est.rotation, truth.rotation, sym) * 180.0 / M_PI,
          translation_error_m(est, truth, sym) * 1e3};
}

bool pose_within(const Identification& id, const Similarity& truth, const Symmetry& sym) {
  const auto [deg, mm] = pose_error(id, truth, sym);
  return deg < 5.0 && mm < 10.0;
}

std::string load_set(const std::string& path, std::vector<SetEntry>* entries, PartSet* set) {
  std::ifstream in(path);
  if (!in) return path + ": cannot open the part set";
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("parts") || !j["parts"].is_array())
    return path + ": not a part set (no \"parts\" array)";
  const double units = j.value("units_to_m", 1.0);
  std::vector<std::string> meshes;
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  for (const auto& p : j["parts"]) {
    if (!p.contains("name") || !p.contains("mesh") || !p.contains("half"))
      return path + ": a part lacks \"name\", \"mesh\" or \"half\"";
    entries->push_back(
        {p["name"].get<std::string>(), p["half"].get<std::string>(), p.value("family", "")});
    meshes.push_back((dir / p["mesh"].get<std::string>()).string());
  }
  *set = load_mesh_list(meshes, units);
  if (!set->ok()) return set->error;
  for (std::size_t i = 0; i < entries->size(); ++i) set->parts[i].name = (*entries)[i].name;
  return "";
}

void print_confusion(const char* title, const Outcome& o) {
  std::printf("  %s (rows truth, columns answer)\n", title);
  for (const auto& [truth, row] : o.confusion) {
    std::printf("    %-18s", truth.c_str());
    for (const auto& [answer, count] : row) std::printf(" %s:%d", answer.c_str(), count);
    std::printf("\n");
  }
}

}  // namespace

nlohmann::json run_general_bench(const GeneralBenchOptions& opt) {
  std::vector<SetEntry> entries;
  PartSet set;
  if (const std::string err = load_set(opt.set_path, &entries, &set); !err.empty())
    return {{"gen_error", err}};
  const ModelBuild built = build_models(set, {}, 6000);
  if (!built.error.empty()) return {{"gen_error", built.error}};
  std::vector<const TriangleMesh*> meshes;
  for (const auto& p : set.parts) meshes.push_back(&p.mesh);
  const auto t0 = std::chrono::steady_clock::now();
  const FeatureBaseline base(built.models, meshes, FeatureBaselineConfig{});
  const FeatureSeeder seeder(built.models, meshes, opt.seed_config);
  std::printf(
      "== general set %s: %zu parts, every scan identified against all of them; seed %llu; "
      "figures count the '%s' half (feature baseline and seeder prepared in %.0f ms; global "
      "stage %s)\n",
      opt.set_path.c_str(), set.parts.size(), static_cast<unsigned long long>(opt.seed),
      opt.half.c_str(),
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count(),
      opt.seeds ? "on" : "off");
  if (opt.verbose)
    for (std::size_t i = 0; i < set.parts.size(); ++i) {
      const Symmetry& s = built.models[i].symmetry;
      std::printf("  %-18s %-6s symmetry %s order %d flip %d\n", entries[i].name.c_str(),
                  entries[i].half.c_str(),
                  s.kind == SymmetryKind::kNone     ? "none"
                  : s.kind == SymmetryKind::kCyclic ? "cyclic"
                                                    : "continuous",
                  s.order, s.flip ? 1 : 0);
    }
  const SceneMaker maker;
  nlohmann::json out;
  std::vector<double> all_cpu, all_base_cpu;
  int all_n = 0, all_wrong = 0, all_base_wrong = 0, missed = 0;
  for (const double range : opt.ranges) {
    Outcome w, b;
    for (int t = 0; t < opt.trials; ++t)
      for (std::size_t p = 0; p < set.parts.size(); ++p) {
        if (opt.half != "all" && entries[p].half != opt.half) continue;
        SceneSpec spec;
        spec.range_m = range;
        spec.any_orientation = true;
        const std::uint64_t seed = opt.seed + static_cast<std::uint64_t>(1000 * range) * 1000 +
                                   100 * static_cast<std::uint64_t>(t) + p;
        const RenderedScene scene = maker.make(set.parts[p].mesh, spec, seed);
        const scanner::Scan& scan = scene.frames.front();
        const Segmentation seg =
            segment_scene(scan.points, scan.sensor_origin, segmentation_for_range(range));
        const Points* cluster =
            seg.ok() ? nearest_cluster(seg.clusters, scene.part_centre, 0.1) : nullptr;
        const Points empty;
        if (cluster == nullptr) ++missed;
        const Points& c = cluster ? *cluster : empty;
        const Symmetry& sym = built.models[p].symmetry;
        double c0 = cpu_ms();
        // The global stage is part of the identification's time.
        const std::vector<std::vector<Similarity>> seeds =
            opt.seeds ? seeder.seeds(c, scan.sensor_origin)
                      : std::vector<std::vector<Similarity>>{};
        const Identification a =
            identify_cluster(c, scan.sensor_origin, built.models, opt.identify, seeds);
        const double ms_a = cpu_ms() - c0;
        const bool pose_a = pose_within(a, scene.truth, sym);
        w.add(entries[p].name, a, pose_a, ms_a);
        if (opt.verbose && (a.part != entries[p].name || !pose_a))
          std::printf(
              "  weopa %s at %.1f m (seed %llu, %zu points): %s%s [%s] margin %.2f, pose off "
              "%.1f deg %.1f mm\n",
              entries[p].name.c_str(), range, static_cast<unsigned long long>(seed), c.size(),
              a.part.c_str(), a.part == entries[p].name ? " POSE OFF" : "", a.reason.c_str(),
              a.margin, pose_error(a, scene.truth, sym).first,
              pose_error(a, scene.truth, sym).second);
        if (!opt.baseline) continue;
        c0 = cpu_ms();
        const Identification f = base.identify(c, scan.sensor_origin, opt.identify.noise);
        const double ms_f = cpu_ms() - c0;
        const bool pose_f = pose_within(f, scene.truth, sym);
        b.add(entries[p].name, f, pose_f, ms_f);
        if (opt.verbose && (f.part != entries[p].name || !pose_f))
          std::printf("  base  %s at %.1f m (seed %llu): %s%s [%s]\n", entries[p].name.c_str(),
                      range, static_cast<unsigned long long>(seed), f.part.c_str(),
                      f.part == entries[p].name ? " POSE OFF" : "", f.reason.c_str());
      }
    char key[8];
    (void)std::snprintf(key, sizeof key, "%03d", static_cast<int>(std::lround(range * 100)));
    std::printf(
        "== general set, range %.1f m, %d scans: WEOPA id %.3f, pose ok %d of %d correct, "
        "known-but-wrong %d, "
        "median %.1f ms cpu | baseline id %.3f, pose ok %d of %d, known-but-wrong %d, median %.1f "
        "ms cpu\n",
        range, w.n, w.id_acc(), w.pose_ok, w.correct, w.wrong_known, median_of(w.cpu), b.id_acc(),
        b.pose_ok, b.correct, b.wrong_known, median_of(b.cpu));
    print_confusion("WEOPA confusion", w);
    if (opt.baseline) print_confusion("baseline confusion", b);
    out[std::string("gen_id_acc_") + key] = w.id_acc();
    out[std::string("gen_pose_ok_") + key] = w.pose_acc();
    out[std::string("gen_n_") + key] = w.n;
    out[std::string("base_id_acc_") + key] = b.id_acc();
    out[std::string("base_pose_ok_") + key] = b.pose_acc();
    all_n += w.n;
    all_wrong += w.wrong_known;
    all_base_wrong += b.wrong_known;
    all_cpu.insert(all_cpu.end(), w.cpu.begin(), w.cpu.end());
    all_base_cpu.insert(all_base_cpu.end(), b.cpu.begin(), b.cpu.end());
  }
  out["gen_wrong_known_rate"] = all_n ? static_cast<double>(all_wrong) / all_n : 0.0;
  out["base_wrong_known_rate"] =
      all_n && opt.baseline ? static_cast<double>(all_base_wrong) / all_n : 0.0;
  out["gen_median_ms"] = median_of(all_cpu);
  out["base_median_ms"] = median_of(all_base_cpu);
  out["gen_missed_segmentations"] = missed;
  out["gen_half"] = opt.half;
  out["gen_global_stage"] = opt.seeds;
  out["gen_seed"] = opt.seed;
  return out;
}

}  // namespace hybridcell::bench
