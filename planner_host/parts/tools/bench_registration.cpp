// bench_registration: Iterative-WEOPA vs PCL ICP vs PCL GICP on the paper's look-alike set
// (REAR BEARING, FIRST/SECOND/THIRD COMPRESSOR, EXHAUST TURBINE), virtual Kinect scans at 0.8, 1.2
// and 1.6 m from random poses (fixed seed), through the full segmentation pipeline.
//   bench_registration [--manifest data/jet_engine/manifest.json] [--trials N] [--fused-trials N]
//                      [--seed N] [--baseline-every K] [--ranges a,b,..] [--no-sweep] [--prune F]
//                      [--restart-skip F] [--coarse-points N] [--coarse-iterations N] [--restarts
//                      N]
//                      [--refine-iterations N] [--twist-steps N]
//                      [--data-dir DIR] [--json] [--verbose]
//                      [--general-trials N] [--general-set FILE] [--general-half report|tune|all]
//                      [--general-seed N] [--general-no-baseline] [--general-only]
//                      [--general-no-seeds] [--seed-ransac N]
// --general-trials N (default 0: off) adds the general part set (bench_general.hpp, issue 24):
// parts nobody tuned for, N random poses per part at 0.8 and 1.6 m (or --ranges), WEOPA against
// PCL FPFH + SampleConsensusPrerejective + ICP on the same scans; JSON keys gen_* and base_*.
// --general-only skips the jet-engine set. --general-no-seeds turns the FPFH global stage
// (feature_seeds.hpp) off for the general set; --seed-ransac N sets its RANSAC iterations.
// --baseline-every K runs PCL ICP/GICP on every K-th trial only (same scans, same starts, same
// scoring; PCL ICP costs ~10x WEOPA), K = 0 skips them. Their sample sizes are printed and in
// the JSON (icp_n_080, ...).
// Prints confusion matrices, pose success (rotation < 5 deg modulo symmetry, translation < 1 cm)
// and time per identification (one cluster against all candidates, one thread); with --json the
// last line is one JSON object. --data-dir writes the Fig. 6 / Fig. 7 tables for gnuplot.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "bench_general.hpp"
#include "bench_scenes.hpp"
#include "hybridcell/parts/baselines.hpp"
#include "hybridcell/parts/segmentation.hpp"
#include "hybridcell/parts/tsdf.hpp"

namespace {

using namespace hybridcell;
using namespace hybridcell::parts;
using Clock = std::chrono::steady_clock;

const std::vector<std::string> look_alikes = {
    "REAR BEARING", "FIRST COMPRESSOR", "SECOND COMPRESSOR", "THIRD COMPRESSOR", "EXHAUST TURBINE"};

// Command-line integers: strtol, a value that is not a number reads as 0 (then refused by the
// range checks below).
int to_int(const std::string& s) { return static_cast<int>(std::strtol(s.c_str(), nullptr, 10)); }

double g_last_cpu_ms = 0;  // CPU time of the last timed() call, ms
// Evidence for IdentifyConfig::prune_factor: the largest coarse / CAD-size MSE ratio of the right
// part among its refined fits (pruning is safe while this stays below the factor), and how many
// candidates were pruned.
double g_max_coarse_over_final = 0;
int g_candidates = 0, g_pruned = 0;
// Evidence for IdentifyConfig::restart_skip_factor: the right part's largest principled error /
// leader ratio (skipping is safe while this stays below the factor), and how many were skipped.
double g_max_right_lag = 0;
int g_skipped = 0, g_twisted = 0;
double g_max_twist_gain = 1;  // evidence for the twist sweep's 1.5x gate in identify_cluster

struct Tally {
  int n = 0, correct = 0, pose_ok = 0;
  int sub_correct = 0, sub_pose = 0;  // WEOPA on the scans the baselines also ran on
  std::vector<double> ms, cpu_ms;
  std::map<std::string, std::map<std::string, int>> confusion;
  void add(const std::string& truth, const Identification& id, bool pose, double t) {
    ++n;
    cpu_ms.push_back(g_last_cpu_ms);
    correct += id.part == truth ? 1 : 0;
    pose_ok += (id.part == truth && pose) ? 1 : 0;
    ms.push_back(t);
    ++confusion[truth][id.part];
    for (const auto& c : id.ranking) {
      ++g_candidates;
      g_pruned += c.pruned ? 1 : 0;
      g_skipped += c.restarts_skipped ? 1 : 0;
      g_twisted += c.twist_corrected ? 1 : 0;
      g_max_twist_gain = std::max(g_max_twist_gain, c.twist_gain);
      if (c.name == truth) g_max_right_lag = std::max(g_max_right_lag, c.restart_lag);
      if (c.name == truth && !c.pruned && c.mse_m2 > 0)
        g_max_coarse_over_final = std::max(g_max_coarse_over_final, c.coarse_mse_m2 / c.mse_m2);
    }
  }
  [[nodiscard]] double acc() const { return n ? static_cast<double>(correct) / n : 0; }
  [[nodiscard]] double pose() const { return n ? static_cast<double>(pose_ok) / n : 0; }
};

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool pose_good(const Identification& id, const Similarity& truth, const Symmetry& sym) {
  if (id.ranking.empty()) return false;
  const Similarity& est = id.ranking.front().pose;
  return rotation_error_rad(est.rotation, truth.rotation, sym) < 5.0 * M_PI / 180.0 &&
         translation_error_m(est, truth, sym) < 0.01;
}

// Paired outcomes of WEOPA and one baseline on the same scans (same starts, same scoring): the
// discordant counts decide which is more accurate, by the exact McNemar test.
struct Paired {
  int both = 0, weopa_only = 0, baseline_only = 0, neither = 0;
  void add(bool weopa, bool baseline) {
    both += weopa && baseline ? 1 : 0;
    weopa_only += weopa && !baseline ? 1 : 0;
    baseline_only += !weopa && baseline ? 1 : 0;
    neither += !weopa && !baseline ? 1 : 0;
  }
  void merge(const Paired& o) {
    both += o.both, weopa_only += o.weopa_only, baseline_only += o.baseline_only, neither += o.neither;
  }
};

// Two-sided exact McNemar p-value: under "equally accurate" each discordant pair is a fair coin.
double mcnemar_p(int b, int c) {
  const int n = b + c, k = std::min(b, c);
  if (n == 0) return 1.0;
  double tail = 0, term = std::pow(0.5, n);  // C(n, 0) / 2^n
  for (int i = 0; i <= k; ++i) {
    tail += term;
    term *= static_cast<double>(n - i) / static_cast<double>(i + 1);
  }
  return std::min(1.0, 2.0 * tail);
}

// Pose error of the true part's fit (whatever was ranked first), modulo symmetry: degrees, mm.
// Negative when the truth's candidate was pruned (its pose is then the coarse one, not a result).
std::array<double, 2> truth_pose_error(const Identification& id, const std::string& truth, const Similarity& true_pose,
                                       const Symmetry& sym) {
  for (const auto& c : id.ranking)
    if (c.name == truth && !c.pruned)
      return {rotation_error_rad(c.pose.rotation, true_pose.rotation, sym) * 180.0 / M_PI,
              translation_error_m(c.pose, true_pose, sym) * 1e3};
  return {-1, -1};
}

void print_confusion(const char* title, const Tally& t) {
  std::printf("%s (rows truth, columns answer)\n", title);
  for (const auto& [truth, row] : t.confusion) {
    std::printf("  %-18s", truth.c_str());
    for (const auto& [answer, count] : row) std::printf(" %s:%d", answer.c_str(), count);
    std::printf("\n");
  }
}

double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

// Wall-clock ms into `ms`; the thread's CPU ms into g_last_cpu_ms (on a shared machine the CPU
// time is what one core spends, the wall clock adds the time other processes held the core).
template <typename F>
Identification timed(F&& f, double& ms) {
  const auto t0 = Clock::now();
  const double c0 = thread_cpu_ms();
  Identification id = f();
  g_last_cpu_ms = thread_cpu_ms() - c0;
  ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return id;
}

TsdfConfig fusion_volume(const Eigen::Vector3d& centre) {
  TsdfConfig c;
  c.voxel_m = 0.002;
  c.dims = Eigen::Vector3i(200, 200, 40);
  c.origin = centre - Eigen::Vector3d(0.2, 0.2, centre.z() + 0.02);
  return c;
}

int run(int argc, char** argv) {
  std::string manifest = "data/jet_engine/manifest.json", data_dir;
  int trials = 8, fused_trials = 6, baseline_every = 1;
  std::uint64_t seed = 2018;
  bool json = false, verbose = false, sweep = true;
  double prune = -1;  // --prune F: IdentifyConfig::prune_factor (0: off); default: the library default
  // Overrides of the restart search (IterativeWeopaConfig), for measuring its cost/accuracy trade.
  double restart_skip = -1;  // --restart-skip F: IdentifyConfig::restart_skip_factor (0: off)
  int coarse_points = -1, coarse_iterations = -1, restarts = -1, refine_iterations = -1, twist_steps = -1;
  std::vector<double> ranges = {0.8, 1.2, 1.6};
  bench::GeneralBenchOptions general;
  general.trials = 0;
  bool general_only = false, ranges_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--manifest") manifest = next();
    else if (a == "--trials")
      trials = to_int(next());
    else if (a == "--fused-trials")
      fused_trials = to_int(next());
    else if (a == "--seed") seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--data-dir") data_dir = next();
    else if (a == "--baseline-every")
      baseline_every = to_int(next());
    else if (a == "--no-sweep") sweep = false;
    else if (a == "--prune") prune = std::strtod(next().c_str(), nullptr);
    else if (a == "--restart-skip") restart_skip = std::strtod(next().c_str(), nullptr);
    else if (a == "--coarse-points")
      coarse_points = to_int(next());
    else if (a == "--coarse-iterations")
      coarse_iterations = to_int(next());
    else if (a == "--twist-steps")
      twist_steps = to_int(next());
    else if (a == "--refine-iterations")
      refine_iterations = to_int(next());
    else if (a == "--restarts")
      restarts = to_int(next());
    else if (a == "--general-trials")
      general.trials = to_int(next());
    else if (a == "--general-set")
      general.set_path = next();
    else if (a == "--general-half")
      general.half = next();
    else if (a == "--general-seed")
      general.seed = std::strtoull(next().c_str(), nullptr, 10);
    else if (a == "--general-no-baseline")
      general.baseline = false;
    else if (a == "--general-no-seeds")
      general.seeds = false;
    else if (a == "--seed-ransac")
      general.seed_config.ransac_iterations = to_int(next());
    else if (a == "--general-only")
      general_only = true;
    else if (a == "--ranges") {
      ranges_given = true;
      ranges.clear();
      std::stringstream list(next());
      for (std::string item; std::getline(list, item, ',');)
        ranges.push_back(std::strtod(item.c_str(), nullptr));
    }
    else if (a == "--json") json = true;
    else if (a == "--verbose") verbose = true;
    else { std::cerr << "bench_registration: unknown argument " << a << "\n"; return 2; }
  }
  if (general.seed_config.ransac_iterations < 1) {
    std::cerr << "bench_registration: --seed-ransac must be >= 1\n";
    return 2;
  }
  if (trials < 1 || fused_trials < 0 || baseline_every < 0) {
    std::cerr << "bench_registration: --trials must be >= 1, --fused-trials and --baseline-every >= 0\n";
    return 2;
  }
  // The command line's overrides of the identification settings, for both part sets.
  auto apply_overrides = [&](IdentifyConfig& cfg) {
    if (prune >= 0) cfg.prune_factor = prune;
    if (restart_skip >= 0) cfg.restart_skip_factor = restart_skip;
    if (coarse_points > 0) cfg.weopa.coarse_points = static_cast<std::size_t>(coarse_points);
    if (coarse_iterations > 0) cfg.weopa.coarse_iterations = coarse_iterations;
    if (twist_steps >= 0) cfg.twist_sweep_steps = twist_steps;
    if (refine_iterations > 0) cfg.weopa.refine_iterations = refine_iterations;
    if (restarts > 0) cfg.weopa.max_restarts_without_new_minimum = restarts;
  };
  for (const double r : ranges)
    if (!(r >= 0.5 && r <= 3.5)) { std::cerr << "bench_registration: --ranges values must lie in 0.5..3.5 m\n"; return 2; }
  if (general.half != "report" && general.half != "tune" && general.half != "all") {
    std::cerr << "bench_registration: --general-half must be report, tune or all\n";
    return 2;
  }
  nlohmann::json general_out;
  if (general.trials > 0) {
    if (ranges_given) general.ranges = ranges;
    general.verbose = verbose;
    general.identify.min_pose_margin = 0.10;  // the pose verdict (identify.hpp), on for this set
    apply_overrides(general.identify);
    general_out = bench::run_general_bench(general);
    if (general_out.contains("gen_error")) {
      std::cerr << "bench_registration: " << general_out["gen_error"].get<std::string>() << "\n";
      return 2;
    }
    if (general_only) {
      if (json) std::printf("%s\n", general_out.dump().c_str());
      return 0;
    }
  }
  const PartSet set = load_manifest(manifest);
  if (!set.ok()) { std::cerr << "bench_registration: " << set.error << "\n"; return 2; }
  const ModelBuild built = build_models(set, look_alikes, 6000);
  if (!built.error.empty()) { std::cerr << "bench_registration: " << built.error << "\n"; return 2; }
  const std::vector<PartModel>& models = built.models;
  std::vector<const PartSpec*> specs;
  for (const auto& n : look_alikes)
    for (const auto& s : set.parts)
      if (s.name == n) specs.push_back(&s);

  if (verbose)
    for (const auto& m : models)
      std::printf("  %-18s symmetry %s order %d flip %d axis (%.2f %.2f %.2f)\n", m.name.c_str(),
                  m.symmetry.kind == SymmetryKind::kNone ? "none" : m.symmetry.kind == SymmetryKind::kCyclic ? "cyclic" : "continuous",
                  m.symmetry.order, m.symmetry.flip ? 1 : 0, m.symmetry.axis.x(), m.symmetry.axis.y(), m.symmetry.axis.z());
  IdentifyConfig id_cfg;
  apply_overrides(id_cfg);
  BaselineConfig icp_cfg, gicp_cfg;
  gicp_cfg.method = BaselineMethod::kGicp;
  const BaselineIdentifier icp(models, icp_cfg), gicp(models, gicp_cfg);
  const SegmentationConfig seg_cfg;
  const bench::SceneMaker maker;
  nlohmann::json out;
  std::map<std::string, std::map<std::string, std::vector<double>>> fig6;  // truth -> model -> MSE
  int missed_segments = 0;
  Paired all_pose_icp, all_pose_gicp, all_id_icp, all_id_gicp;
  std::map<std::string, std::vector<double>> all_rot, all_trans;  // method -> truth-fit errors (deg, mm)
  int rot_weopa_lower = 0, rot_icp_lower = 0;  // per scan: whose truth fit has the smaller rotation error
  for (const double range : ranges) {
    Tally w, ic, gi;
    Paired pose_icp, pose_gicp, id_icp, id_gicp;
    for (int t = 0; t < trials; ++t)
      for (std::size_t p = 0; p < specs.size(); ++p) {
        bench::SceneSpec spec;
        spec.range_m = range;
        const std::uint64_t s = seed + static_cast<std::uint64_t>(1000 * range) + 10 * static_cast<std::uint64_t>(t) + p;
        const bench::RenderedScene scene = maker.make(specs[p]->mesh, spec, s);
        const scanner::Scan& scan = scene.frames.front();
        const Segmentation seg = segment_scene(scan.points, scan.sensor_origin, segmentation_for_range(range));
        const Points* cluster = seg.ok() ? bench::nearest_cluster(seg.clusters, scene.part_centre, 0.08) : nullptr;
        const Points empty;
        if (cluster == nullptr) ++missed_segments;
        const Points& c = cluster ? *cluster : empty;
        double ms = 0;
        const Identification a = timed([&] { return identify_cluster(c, scan.sensor_origin, models, id_cfg); }, ms);
        w.add(specs[p]->name, a, pose_good(a, scene.truth, models[p].symmetry), ms);
        if (verbose && a.part != specs[p]->name) {
          std::printf("  miss: %s at %.1f m (%zu points): %s [%s]\n", specs[p]->name.c_str(), range, c.size(), a.part.c_str(), a.reason.c_str());
          for (const auto& r : a.ranking)
            std::printf("     %-18s mse %.3f cm2 (scaled %.3f) misfit %.3f scale %.3f%s\n", r.name.c_str(), r.mse_m2 * 1e4,
                        r.scaled_mse_m2 * 1e4, r.misfit_m2 * 1e4, r.scale, r.scale_flag ? " FLAG" : "");
        }
        if (verbose && a.part == specs[p]->name && !pose_good(a, scene.truth, models[p].symmetry)) {
          const Similarity& est = a.ranking.front().pose;
          // Tilt: angle between the estimated and true symmetry axes (either direction, the parts flip).
          const Eigen::Vector3d ax_est = est.rotation * models[p].symmetry.axis, ax_true = scene.truth.rotation * models[p].symmetry.axis;
          const double tilt = std::acos(std::min(1.0, std::abs(ax_est.dot(ax_true))));
          const Eigen::Vector3d offset = est.apply(models[p].symmetry.center) - scene.truth.apply(models[p].symmetry.center);
          std::printf("  pose off: %s at %.1f m (%zu points): rotation %.1f deg (tilt %.1f), translation %.1f mm (%.1f along the axis), scale %.3f\n",
                      specs[p]->name.c_str(), range, c.size(),
                      rotation_error_rad(est.rotation, scene.truth.rotation, models[p].symmetry) * 180 / M_PI, tilt * 180 / M_PI,
                      translation_error_m(est, scene.truth, models[p].symmetry) * 1e3, std::abs(offset.dot(ax_true)) * 1e3,
                      a.ranking.front().scale);
          // Diagnostic: is the true pose a better minimum (search failure) or not (ambiguous view)?
          double var = 0;
          const std::vector<double> wt = noise_weights(c, scan.sensor_origin, id_cfg.noise, &var);
          WeopaConfig rigid = id_cfg.weopa.fit;
          rigid.estimate_scale = false;
          const WeopaResult at_truth = fit_weopa(c, wt, models[p].cloud.tree, scene.truth.inverse(), rigid);
          const WeopaResult at_est = fit_weopa(c, wt, models[p].cloud.tree, est.inverse(), rigid);
          std::printf("     polished from truth mse %.4f cm2, from estimate %.4f cm2\n", at_truth.mse_m2 * 1e4, at_est.mse_m2 * 1e4);
        }
        if (range < 1.0)
          for (const auto& r : a.ranking) fig6[specs[p]->name][r.name].push_back(r.mse_m2 * 1e4);
        // Whole trials (all five parts), so the subset is not one part's scans.
        const bool baseline = baseline_every > 0 && t % baseline_every == 0;
        if (!baseline) continue;
        w.sub_correct += a.part == specs[p]->name ? 1 : 0;
        w.sub_pose += (a.part == specs[p]->name && pose_good(a, scene.truth, models[p].symmetry)) ? 1 : 0;
        const Identification b = timed([&] { return icp.identify(c, scan.sensor_origin, id_cfg.noise); }, ms);
        ic.add(specs[p]->name, b, pose_good(b, scene.truth, models[p].symmetry), ms);
        const Identification g = timed([&] { return gicp.identify(c, scan.sensor_origin, id_cfg.noise); }, ms);
        gi.add(specs[p]->name, g, pose_good(g, scene.truth, models[p].symmetry), ms);
        const std::string& truth = specs[p]->name;
        const Symmetry& sym = models[p].symmetry;
        const bool a_pose = a.part == truth && pose_good(a, scene.truth, sym);
        pose_icp.add(a_pose, b.part == truth && pose_good(b, scene.truth, sym));
        pose_gicp.add(a_pose, g.part == truth && pose_good(g, scene.truth, sym));
        id_icp.add(a.part == truth, b.part == truth);
        id_gicp.add(a.part == truth, g.part == truth);
        const auto ea = truth_pose_error(a, truth, scene.truth, sym), eb = truth_pose_error(b, truth, scene.truth, sym),
                   eg = truth_pose_error(g, truth, scene.truth, sym);
        if (ea[0] >= 0 && eb[0] >= 0 && eg[0] >= 0) {
          for (const auto& [name, e] : {std::pair{"weopa", ea}, std::pair{"icp", eb}, std::pair{"gicp", eg}}) {
            all_rot[name].push_back(e[0]);
            all_trans[name].push_back(e[1]);
          }
          rot_weopa_lower += ea[0] < eb[0] ? 1 : 0;
          rot_icp_lower += eb[0] < ea[0] ? 1 : 0;
        }
      }
    char key[8];
    (void)std::snprintf(key, sizeof key, "%03d", static_cast<int>(std::lround(range * 100)));
    std::printf("== range %.1f m: %d scans (ICP/GICP on %d of them)\n", range, w.n, ic.n);
    std::printf("  WEOPA id %.3f pose %.3f median %.1f ms (cpu %.1f) | ICP id %.3f pose %.3f median %.1f ms (cpu %.1f) | "
                "GICP id %.3f pose %.3f median %.1f ms (cpu %.1f)\n",
                w.acc(), w.pose(), median(w.ms), median(w.cpu_ms), ic.acc(), ic.pose(), median(ic.ms), median(ic.cpu_ms),
                gi.acc(), gi.pose(), median(gi.ms), median(gi.cpu_ms));
    // Same scans only: the baselines ran on every K-th, so compare WEOPA on that subset too.
    std::printf("  on the ICP/GICP subset (%d scans): WEOPA id %d pose %d | ICP id %d pose %d | GICP id %d pose %d\n", ic.n,
                w.sub_correct, w.sub_pose, ic.correct, ic.pose_ok, gi.correct, gi.pose_ok);
    std::printf("  paired with ICP: pose ok both %d, WEOPA only %d, ICP only %d, neither %d (McNemar p = %.3g); "
                "id WEOPA only %d, ICP only %d\n", pose_icp.both, pose_icp.weopa_only, pose_icp.baseline_only,
                pose_icp.neither, mcnemar_p(pose_icp.weopa_only, pose_icp.baseline_only), id_icp.weopa_only,
                id_icp.baseline_only);
    std::printf("  paired with GICP: pose ok WEOPA only %d, GICP only %d (McNemar p = %.3g); id WEOPA only %d, GICP only %d\n",
                pose_gicp.weopa_only, pose_gicp.baseline_only, mcnemar_p(pose_gicp.weopa_only, pose_gicp.baseline_only),
                id_gicp.weopa_only, id_gicp.baseline_only);
    all_pose_icp.merge(pose_icp);
    all_pose_gicp.merge(pose_gicp);
    all_id_icp.merge(id_icp);
    all_id_gicp.merge(id_gicp);
    print_confusion("  WEOPA confusion", w);
    print_confusion("  ICP confusion", ic);
    print_confusion("  GICP confusion", gi);
    out[std::string("weopa_id_acc_") + key] = w.acc();
    out[std::string("icp_id_acc_") + key] = ic.acc();
    out[std::string("gicp_id_acc_") + key] = gi.acc();
    out[std::string("weopa_pose_ok_") + key] = w.pose();
    out[std::string("n_") + key] = w.n;
    out[std::string("icp_n_") + key] = ic.n;
    out[std::string("weopa_id_acc_subset_") + key] = ic.n ? static_cast<double>(w.sub_correct) / ic.n : 0.0;
    out[std::string("weopa_pose_ok_subset_") + key] = ic.n ? static_cast<double>(w.sub_pose) / ic.n : 0.0;
    out[std::string("icp_pose_ok_") + key] = ic.pose();
    out[std::string("gicp_pose_ok_") + key] = gi.pose();
    for (auto* pair : {&w, &ic, &gi}) {
      const char* name = pair == &w ? "weopa" : pair == &ic ? "icp" : "gicp";
      auto& all = out["_ms"][name];
      for (double m : pair->ms) all.push_back(m);
      auto& cpu = out["_cpu"][name];
      for (double m : pair->cpu_ms) cpu.push_back(m);
    }
  }
  for (const char* name : {"weopa", "icp", "gicp"}) {
    const auto& list = out["_ms"][name];
    const std::vector<double> v = list.is_array() ? list.get<std::vector<double>>() : std::vector<double>{};
    out[std::string(name) + "_median_ms"] = median(v);
    const auto& cpu = out["_cpu"][name];
    out[std::string(name) + "_median_cpu_ms"] = median(cpu.is_array() ? cpu.get<std::vector<double>>() : std::vector<double>{});
  }
  // Accuracy against the baselines over every paired scan of every range.
  auto paired_json = [&](const char* key, const Paired& p) {
    out[key] = {{"both", p.both}, {"weopa_only", p.weopa_only}, {"baseline_only", p.baseline_only},
                {"neither", p.neither}, {"mcnemar_p", mcnemar_p(p.weopa_only, p.baseline_only)}};
  };
  paired_json("paired_pose_icp", all_pose_icp);
  paired_json("paired_pose_gicp", all_pose_gicp);
  paired_json("paired_id_icp", all_id_icp);
  paired_json("paired_id_gicp", all_id_gicp);
  for (const char* name : {"weopa", "icp", "gicp"}) {
    out[std::string(name) + "_truth_rot_err_median_deg"] = median(all_rot[name]);
    out[std::string(name) + "_truth_trans_err_median_mm"] = median(all_trans[name]);
  }
  // Sign test on the rotation error of the true part's fit, scan by scan.
  out["rot_err_weopa_lower"] = rot_weopa_lower;
  out["rot_err_icp_lower"] = rot_icp_lower;
  out["rot_err_sign_test_p"] = mcnemar_p(rot_weopa_lower, rot_icp_lower);
  std::printf("== all ranges, paired with ICP (%d scans): pose ok WEOPA only %d, ICP only %d, McNemar p = %.3g; "
              "id WEOPA only %d, ICP only %d\n",
              all_pose_icp.both + all_pose_icp.weopa_only + all_pose_icp.baseline_only + all_pose_icp.neither,
              all_pose_icp.weopa_only, all_pose_icp.baseline_only,
              mcnemar_p(all_pose_icp.weopa_only, all_pose_icp.baseline_only), all_id_icp.weopa_only,
              all_id_icp.baseline_only);
  std::printf("   true part's fit: median rotation error WEOPA %.2f / ICP %.2f / GICP %.2f deg, translation %.2f / %.2f / %.2f mm; "
              "WEOPA lower rotation error on %d scans, ICP on %d (sign test p = %.3g)\n",
              median(all_rot["weopa"]), median(all_rot["icp"]), median(all_rot["gicp"]), median(all_trans["weopa"]),
              median(all_trans["icp"]), median(all_trans["gicp"]), rot_weopa_lower, rot_icp_lower,
              mcnemar_p(rot_weopa_lower, rot_icp_lower));
  out.erase("_ms");
  out.erase("_cpu");
  out["missed_segmentations"] = missed_segments;
  out["prune_factor"] = id_cfg.prune_factor;
  out["restart_skip_factor"] = id_cfg.restart_skip_factor;
  out["right_part_max_restart_lag"] = g_max_right_lag;
  out["restarts_skipped_fraction"] = g_candidates ? static_cast<double>(g_skipped) / g_candidates : 0.0;
  out["coarse_points"] = id_cfg.weopa.coarse_points;
  out["coarse_iterations"] = id_cfg.weopa.coarse_iterations;
  out["twist_sweep_steps"] = id_cfg.twist_sweep_steps;
  out["max_twist_gain"] = g_max_twist_gain;
  out["twist_corrected_fraction"] = g_candidates ? static_cast<double>(g_twisted) / g_candidates : 0.0;
  out["refine_iterations"] = id_cfg.weopa.refine_iterations;
  out["restarts_without_new_minimum"] = id_cfg.weopa.max_restarts_without_new_minimum;
  out["right_part_max_coarse_over_final"] = g_max_coarse_over_final;
  out["pruned_fraction"] = g_candidates ? static_cast<double>(g_pruned) / g_candidates : 0.0;

  // Scan refinement at 1.6 m: the same scenes identified from 1, 5 and 20 fused frames.
  for (const int frames : {1, 5, 20}) {
    Tally w;
    double fuse_ms = 0;
    for (int t = 0; t < fused_trials; ++t)
      for (std::size_t p = 0; p < specs.size(); ++p) {
        bench::SceneSpec spec;
        spec.range_m = 1.6;
        spec.frames = frames;
        const bench::RenderedScene scene = maker.make(specs[p]->mesh, spec, seed + 77 + 10 * static_cast<std::uint64_t>(t) + p);
        std::vector<DepthImage> depth;
        for (const auto& f : scene.frames) depth.push_back(f.depth);
        const auto t0 = Clock::now();
        const FusionResult fused = fuse_frames(depth, fusion_volume(scene.part_centre));
        fuse_ms += std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
        const Eigen::Vector3d origin = scene.frames.front().sensor_origin;
        const Segmentation seg = segment_scene(fused.cloud, origin, segmentation_for_range(1.6));
        const Points* cluster = seg.ok() ? bench::nearest_cluster(seg.clusters, scene.part_centre, 0.08) : nullptr;
        const Points empty;
        double ms = 0;
        const Identification a = timed([&] { return identify_cluster(cluster ? *cluster : empty, origin, models, id_cfg); }, ms);
        w.add(specs[p]->name, a, pose_good(a, scene.truth, models[p].symmetry), ms);
      }
    std::printf("== refinement at 1.6 m, %2d frames: WEOPA id %.3f pose %.3f (fusion %.0f ms per scene)\n", frames,
                w.acc(), w.pose(), w.n ? fuse_ms / w.n : 0.0);
    out["weopa_id_acc_160_fused" + std::to_string(frames)] = w.acc();
    out["weopa_pose_ok_160_fused" + std::to_string(frames)] = w.pose();
    out["fusion_ms_per_scene_" + std::to_string(frames)] = w.n ? fuse_ms / w.n : 0.0;
  }

  // Fig. 7: MSE of the correct model and time per identification against cluster density.
  std::vector<std::array<double, 3>> fig7;
  for (const std::size_t density : {25, 50, 100, 200, 400, 800, 1600}) {
    if (!sweep) break;
    IdentifyConfig cfg = id_cfg;
    cfg.max_cluster_points = density;
    std::vector<double> mse, ms_all;
    for (std::size_t p = 0; p < specs.size(); ++p) {
      bench::SceneSpec spec;
      spec.range_m = 0.8;
      const bench::RenderedScene scene = maker.make(specs[p]->mesh, spec, seed + 555 + p);
      const scanner::Scan& scan = scene.frames.front();
      SegmentationConfig dense = seg_cfg;
      dense.voxel_leaf_m = 0.0015;  // keep enough points for the densest setting
      const Segmentation seg = segment_scene(scan.points, scan.sensor_origin, dense);
      const Points* cluster = seg.ok() ? bench::nearest_cluster(seg.clusters, scene.part_centre, 0.08) : nullptr;
      if (cluster == nullptr) continue;
      double ms = 0;
      const Identification a = timed([&] { return identify_cluster(*cluster, scan.sensor_origin, models, cfg); }, ms);
      for (const auto& r : a.ranking)
        if (r.name == specs[p]->name) mse.push_back(r.mse_m2 * 1e4);
      ms_all.push_back(ms);
    }
    double m = 0;
    for (double x : mse) m += x / static_cast<double>(std::max<std::size_t>(1, mse.size()));
    fig7.push_back({static_cast<double>(density), m, median(ms_all)});
    std::printf("== density %4zu points: MSE of the right model %.4f cm2, median %.1f ms\n", density, m, median(ms_all));
  }

  if (!data_dir.empty() && sweep) {
    std::ofstream f7(data_dir + "/parts_fig7.dat");
    f7 << "# cluster points, mean MSE of the correct model (cm^2), median time per identification (ms), 0.8 m\n";
    for (const auto& row : fig7) f7 << row[0] << " " << row[1] << " " << row[2] << "\n";
    std::ofstream f6(data_dir + "/parts_fig6.dat");
    f6 << "# mean WEOPA MSE (cm^2) of each look-alike cluster (rows) against each model (columns), 0.8 m\n# cluster";
    for (const auto& m : look_alikes) f6 << " \"" << m << "\"";
    f6 << "\n";
    for (const auto& truth : look_alikes) {
      f6 << "\"" << truth << "\"";
      for (const auto& m : look_alikes) {
        const auto& v = fig6[truth][m];
        double mean = 0;
        for (double x : v) mean += x;
        f6 << " " << (v.empty() ? 0.0 : mean / static_cast<double>(v.size()));
      }
      f6 << "\n";
    }
  }
  for (const auto& [k, v] : general_out.items()) out[k] = v;
  if (json) std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

// A file the bench cannot read or a JSON error ends the run with a message, not an abort.
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "bench_registration: " << e.what() << "\n";
    return 2;
  }
}
