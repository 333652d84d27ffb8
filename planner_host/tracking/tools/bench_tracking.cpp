// bench_tracking: replays the mocap clips (CMU 01_01 walking the cell, Boxing_Toes beside it)
// through 1, 2, 4 and 6 virtual Kinects and scores the fused tracks against the clips' ground
// truth: joint RMS error, share of time tracked, sphere coverage of the true bones, identity
// switches, compute time per fused frame and the data age at publication.
//
// Then the seed sweep: 4 and 6 sensors over `--seeds` seeds from `--sweep-from` (each seed draws
// its own sensor phases, noise and calibration error), every seed's RMS printed, and the worst
// and median seed reported, so a figure cannot rest on one lucky seed.
//
// Then, over the same seeds, the extrinsic calibration from people (calib_err_*) and the
// knocked-sensor check (knock_detect_s, knock_false_alarms); see calibration() below. With the
// 4-sensor run, the tracker's own uncertainty estimate (uncertainty_*; see uncertainty()).
//
// Usage: bench_tracking [--json] [--seconds S] [--seed N] [--seeds K] [--sweep-from N]
//                       [--config tracking.json]
// With --json the last line is one JSON object (keys in docs/tracking.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/humans/scene.hpp"
#include "hybridcell/tracking/calibration_eval.hpp"
#include "hybridcell/tracking/evaluation.hpp"
#include "hybridcell/tracking/extrinsic_calibration.hpp"

namespace {

using namespace hybridcell;

struct Options {
  bool json = false;
  double seconds = 20.0;
  std::uint64_t seed = 42;
  int seeds = 10;                 // seed sweep length (0: no sweep)
  std::uint64_t sweep_from = 42;  // first seed of the sweep
  std::string config;
};

// Whole-string numbers only: a typo ("--seeds 1O") is a usage error, not a silent 1.
bool to_double(const char* text, double* out) {
  char* end = nullptr;
  *out = std::strtod(text, &end);
  return end != text && *end == '\0';
}
bool to_u64(const char* text, std::uint64_t* out) {
  char* end = nullptr;
  *out = std::strtoull(text, &end, 10);
  return end != text && *end == '\0' && text[0] != '-';
}

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      o->json = true;
    } else if (a == "--seconds" && i + 1 < argc) {
      if (!to_double(argv[++i], &o->seconds) || !(o->seconds >= 2 && o->seconds <= 600))
        return false;
    } else if (a == "--seed" && i + 1 < argc) {
      if (!to_u64(argv[++i], &o->seed)) return false;
    } else if (a == "--seeds" && i + 1 < argc) {
      std::uint64_t seeds = 0;
      if (!to_u64(argv[++i], &seeds) || seeds > 1000) return false;
      o->seeds = static_cast<int>(seeds);
    } else if (a == "--sweep-from" && i + 1 < argc) {
      if (!to_u64(argv[++i], &o->sweep_from)) return false;
    } else if (a == "--config" && i + 1 < argc) {
      o->config = argv[++i];
    } else {
      return false;
    }
  }
  return true;
}

// The seed sweep: 4 and 6 sensors at `opt.seeds` consecutive seeds, worst and median RMS.
void sweep(const Options& opt, const tracking::TrackerConfig& config,
           const std::shared_ptr<const humans::KinectClip>& walker,
           const std::shared_ptr<const humans::KinectClip>& boxer, nlohmann::json* out) {
  if (opt.seeds == 0) return;
  for (int n : {4, 6}) {
    std::vector<double> rms;
    std::printf("%d sensors, seeds %llu..%llu: rms mm", n,
                static_cast<unsigned long long>(opt.sweep_from),
                static_cast<unsigned long long>(opt.sweep_from +
                                                static_cast<std::uint64_t>(opt.seeds) - 1));
    for (int i = 0; i < opt.seeds; ++i) {
      const std::uint64_t seed = opt.sweep_from + static_cast<std::uint64_t>(i);
      humans::Scene scene = tracking::benchmark_scene(n, seed, walker, boxer);
      tracking::EvalConfig eval;
      eval.seed = seed;
      rms.push_back(tracking::evaluate(scene, opt.seconds, config, eval).rms_m * 1e3);
      std::printf(" %.1f", rms.back());
    }
    std::vector<double> sorted = rms;
    std::sort(sorted.begin(), sorted.end());
    // Median of an even count: the mean of the two middle seeds.
    const std::size_t m = sorted.size();
    const double median = m % 2 == 1 ? sorted[m / 2] : 0.5 * (sorted[m / 2 - 1] + sorted[m / 2]);
    std::printf("; worst %.1f, median %.1f\n", sorted.back(), median);
    const std::string k = std::to_string(n);
    (*out)["rms_mm_" + k + "_worst_seed"] = sorted.back();
    (*out)["rms_mm_" + k + "_median_seed"] = median;
    (*out)["rms_mm_" + k + "_seeds"] = rms;
  }
  (*out)["sweep_seeds"] = {opt.sweep_from,
                           opt.sweep_from + static_cast<std::uint64_t>(opt.seeds) - 1};
}

// Extrinsic calibration from people and its check, over the sweep's seeds: calibrate_sensors'
// method on 30 s of the walker alone through 4 sensors, started 20 cm and 10 deg off on every
// sensor but the reference (1); then the benchmark cell (two people) with sensor 2 shifted by
// 10 cm at 10 s (the virtual Kinect's knocked-sensor fault), watched by the check.
void calibration(const Options& opt, const std::shared_ptr<const humans::KinectClip>& walker,
                 const std::shared_ptr<const humans::KinectClip>& boxer, nlohmann::json* out) {
  const int seeds = std::max(opt.seeds, 1);
  const std::uint64_t from = opt.seeds > 0 ? opt.sweep_from : opt.seed;
  std::vector<double> err_mm, err_deg, detect_s;
  int false_alarms = 0;
  double clean_score_mm = 0;
  for (int i = 0; i < seeds; ++i) {
    const std::uint64_t seed = from + static_cast<std::uint64_t>(i);
    humans::Scene walk = tracking::walking_scene(4, seed, walker);
    const tracking::Calibration start =
        tracking::perturbed_calibration(walk, 1, 0.20, 10 * M_PI / 180, seed);
    const tracking::ExtrinsicResult r =
        tracking::calibrate_extrinsics(tracking::frames_of(walk.run(30.0)), start, 1);
    const tracking::CalibrationErrors e = tracking::calibration_errors(r.calibration, walk);
    err_mm.push_back(e.max_m * 1e3);
    err_deg.push_back(e.max_rad * 180 / M_PI);

    humans::Scene cell = tracking::benchmark_scene(4, seed, walker, boxer);
    tracking::KnockRun knock;
    cell.sensor(1).add_fault({humans::FaultKind::kShifted, knock.knock_s, 1e9, 0.10});
    tracking::EvalConfig eval;
    eval.seed = seed;
    const tracking::KnockResult k = tracking::run_knock_check(
        cell, tracking::nominal_calibration(cell, eval), knock, tracking::MonitorConfig{});
    detect_s.push_back(k.detect_s < 0 ? 1e9 : k.detect_s);
    false_alarms += k.false_alarms;
    clean_score_mm = std::max(clean_score_mm, k.clean_score_max_m * 1e3);
    std::printf(
        "calibration seed %llu: %.1f mm, %.3f deg; knock detected after %.1f s, %d false alarms\n",
        static_cast<unsigned long long>(seed), err_mm.back(), err_deg.back(), k.detect_s,
        k.false_alarms);
  }
  (*out)["calib_err_mm_max"] = *std::max_element(err_mm.begin(), err_mm.end());
  (*out)["calib_err_deg_max"] = *std::max_element(err_deg.begin(), err_deg.end());
  (*out)["knock_detect_s"] = *std::max_element(detect_s.begin(), detect_s.end());
  (*out)["knock_false_alarms"] = false_alarms;
  (*out)["knock_clean_score_mm_max"] = clean_score_mm;
  (*out)["calib_err_mm_seeds"] = err_mm;
  (*out)["knock_detect_s_seeds"] = detect_s;
}

// The tracker's own uncertainty (FusedHumans::uncertainty_m, the Z_d it reports) in the 4-sensor
// cell at the shipped seed: `calibrated` is that run; then the same cell with sensor 2 knocked
// by 5 cm (the virtual Kinect's shifted-sensor fault from the start, the tracker unaware), and
// the calibrated cell once more with half the sigma padding.
void uncertainty(const Options& opt, const tracking::TrackerConfig& config,
                 const tracking::EvalResult& calibrated,
                 const std::shared_ptr<const humans::KinectClip>& walker,
                 const std::shared_ptr<const humans::KinectClip>& boxer, nlohmann::json* out) {
  humans::Scene knocked = tracking::benchmark_scene(4, opt.seed, walker, boxer);
  knocked.sensor(1).add_fault({humans::FaultKind::kShifted, 0, 1e9, 0.05});
  tracking::EvalConfig eval;
  eval.seed = opt.seed;
  const tracking::EvalResult k = tracking::evaluate(knocked, opt.seconds, config, eval);
  // At the shipped 3 sigma the padding alone covers nearly every joint; at half of it, the share
  // the estimate adds shows.
  tracking::TrackerConfig half = config;
  half.spheres.pad_sigmas *= 0.5;
  humans::Scene again = tracking::benchmark_scene(4, opt.seed, walker, boxer);
  const tracking::EvalResult h = tracking::evaluate(again, opt.seconds, half, eval);
  std::printf(
      "uncertainty, 4 sensors calibrated, padding %.1f sigma: true error within padding + "
      "estimate %.2f %% (padding alone %.2f %%)\n",
      half.spheres.pad_sigmas, h.uncertainty_cover * 100, h.sigma_cover * 100);
  (*out)["uncertainty_cover_pct_half_pad"] = h.uncertainty_cover * 100;
  (*out)["uncertainty_sigma_cover_pct_half_pad"] = h.sigma_cover * 100;
  for (const auto& [name, r] : {std::pair{"calibrated", &calibrated}, std::pair{"knocked", &k}}) {
    std::printf(
        "uncertainty, 4 sensors %s: median %.1f mm (estimate at %.1f %% of instants), "
        "true error within padding + estimate %.2f %% (padding alone %.2f %%), "
        "p95 error beyond padding %.1f mm\n",
        name, r->uncertainty_m_median * 1e3, r->uncertainty_share * 100, r->uncertainty_cover * 100,
        r->sigma_cover * 100, r->beyond_pad_p95_m * 1e3);
  }
  (*out)["uncertainty_mm_median"] = calibrated.uncertainty_m_median * 1e3;
  (*out)["uncertainty_cover_pct"] = calibrated.uncertainty_cover * 100;
  (*out)["uncertainty_sigma_cover_pct"] = calibrated.sigma_cover * 100;
  (*out)["uncertainty_beyond_pad_p95_mm"] = calibrated.beyond_pad_p95_m * 1e3;
  (*out)["uncertainty_mm_knocked"] = k.uncertainty_m_median * 1e3;
  (*out)["uncertainty_cover_pct_knocked"] = k.uncertainty_cover * 100;
  (*out)["uncertainty_beyond_pad_p95_mm_knocked"] = k.beyond_pad_p95_m * 1e3;
}

}  // namespace

namespace {

int run(const Options& opt) {
  tracking::TrackerConfig config;
  std::shared_ptr<const humans::KinectClip> walker;
  std::shared_ptr<const humans::KinectClip> boxer;
  try {
    if (!opt.config.empty()) config = tracking::load_tracker_config(opt.config);
    const std::string dir = humans::kMocapDir;
    walker = std::make_shared<humans::KinectClip>(humans::load_kinect_clip(dir + "/01_01.bvh", 1.78));
    boxer = std::make_shared<humans::KinectClip>(humans::load_kinect_clip(dir + "/Boxing_Toes.bvh", 1.70));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_tracking: %s\n", e.what());
    return 1;
  }
  std::printf("bench_tracking: seed %llu, %.0f s per run, 2 people (01_01 walking, Boxing_Toes)\n",
              static_cast<unsigned long long>(opt.seed), opt.seconds);
  nlohmann::json out;
  out["seed"] = opt.seed;
  out["seconds"] = opt.seconds;
  for (int n : {1, 2, 4, 6}) {
    humans::Scene scene = tracking::benchmark_scene(n, opt.seed, walker, boxer);
    tracking::EvalConfig eval;
    eval.seed = opt.seed;
    const tracking::EvalResult r = tracking::evaluate(scene, opt.seconds, config, eval);
    int switches = 0;
    for (const auto& p : r.people) switches += p.id_switches;
    std::printf("%d sensors: rms %.1f mm (walker %.1f, boxer %.1f), tracked %.1f %%, coverage %.3f %%, "
                "id switches %d, %.1f us/frame (median %.1f, p99 %.1f), data age %.1f ms, %zu frames\n",
                n, r.rms_m * 1e3, r.people[0].rms_m * 1e3, r.people[1].rms_m * 1e3,
                r.tracked_share * 100, r.coverage * 100, switches, r.frame_us_mean, r.frame_us_median, r.frame_us_p99,
                r.data_age_ms, r.deliveries);
    const std::string k = std::to_string(n);
    out["rms_mm_" + k] = r.rms_m * 1e3;
    out["tracked_share_" + k] = r.tracked_share;
    out["coverage_" + k] = r.coverage;
    out["id_switches_" + k] = switches;
    out["frame_us_" + k + "x2"] = r.frame_us_mean;
    out["frame_us_median_" + k + "x2"] = r.frame_us_median;
    out["frame_us_p99_" + k + "x2"] = r.frame_us_p99;
    out["data_age_ms_" + k] = r.data_age_ms;
    if (n == 4) uncertainty(opt, config, r, walker, boxer, &out);
    if (n == 6) {
      // One fused frame of the whole cell: every sensor's frame fused and the spheres published
      // (mean per frame, pre-emptions on a shared machine included, times six).
      out["fuse_us_6x2"] = r.frame_us_mean * 6;
      out["fuse_us_6x2_median"] = r.frame_us_median * 6;
      out["latency_added_us"] = r.frame_us_mean;
      // The cell's own cycle: six sensor frames fused, then one publication (snapshot + spheres);
      // the figure above also counts a snapshot after every frame, as the benchmark takes one.
      out["add_frame_us_median"] = r.add_us_median;
      out["publish_us_median"] = r.publish_us_median;
      out["fuse_us_6x2_cycle_median"] = 6 * r.add_us_median + r.publish_us_median;
    }
  }
  sweep(opt, config, walker, boxer, &out);
  calibration(opt, walker, boxer, &out);
  std::printf(
      "targets: rms_mm_4 <= 40, coverage_4 = 1, fuse_us_6x2 <= 50, rms_mm_4_worst_seed <= 35, "
      "rms_mm_4_median_seed <= 30, rms_mm_6_worst_seed <= 30, calib_err_mm_max <= 10, "
      "calib_err_deg_max <= 0.5, knock_detect_s <= 10\n");
  if (opt.json) std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  if (!parse(argc, argv, &opt)) {
    std::fprintf(stderr,
                 "usage: bench_tracking [--json] [--seconds 2..600] [--seed N] [--seeds 0..1000] "
                 "[--sweep-from N] [--config file]\n");
    return 2;
  }
  try {
    return run(opt);
  } catch (const std::exception& e) {  // a clip, a config or the JSON output failed
    std::fprintf(stderr, "bench_tracking: %s\n", e.what());
    return 1;
  }
}
