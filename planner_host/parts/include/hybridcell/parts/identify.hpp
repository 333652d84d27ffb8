// Identification of one scanned cluster against every candidate part of the assembly (paper
// section 5.2/5.3): Iterative-WEOPA against each model, candidates sorted by MSE; the best is
// accepted only when its MSE is below the threshold, it beats the runner-up by a margin, and its
// scale is near 1 (the paper's "different part" flag). Otherwise the cluster is "unknown".
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "hybridcell/parts/mesh.hpp"
#include "hybridcell/parts/noise_model.hpp"
#include "hybridcell/parts/symmetry.hpp"
#include "hybridcell/parts/weopa.hpp"

namespace hybridcell::parts {

struct PartModel {
  std::string name;
  ModelCloud cloud;      // surface samples of the CAD mesh, part frame, m
  Symmetry symmetry;
};

// Samples `samples` surface points (deterministic seed) and builds the k-d tree. The symmetry
// centre defaults to the mesh's bounding-box centre projected on the axis when not given.
[[nodiscard]] PartModel make_part_model(const std::string& name, const TriangleMesh& mesh, std::size_t samples,
                                        const Symmetry& symmetry);

struct IdentifyConfig {
  IterativeWeopaConfig weopa;
  // Paper: "MSE on point correspondence below 0.09 is a true positive". We read it as 0.09 cm^2
  // (3 mm RMS) of shape misfit: the compared value is the weighted MSE minus the noise model's
  // expected variance of the cluster (see docs/parts.md), so the threshold holds at any range.
  double accept_mse_m2 = 0.09e-4;
  double min_margin = 0.10;          // runner-up MSE must exceed the best by this fraction
  double scale_tolerance = 0.06;     // |model->scan scale - 1| above this flags a different part
  std::size_t max_cluster_points = 400;  // clusters are strided down to this many points (cost bound)
  // Pruning: candidates are refined in order of their coarse error; one whose coarse error
  // exceeds prune_factor * (1 + min_margin) * the best CAD-size MSE so far is not refined. Rule:
  // refinement lowers the right part's error by a factor of at most 4.02 (measured, 180 scans,
  // docs/parts.md), so any candidate within the margin of the best is always refined and a
  // pruned one could neither win nor spoil the margin. 0 disables pruning (every candidate refined).
  double prune_factor = 5.0;
  // Restart skipping: every candidate's principled starts run first; then candidates run their
  // random restarts in order of their principled error, and one whose principled error exceeds
  // restart_skip_factor * the best coarse error of the candidates before it gets none (its coarse
  // error is then its principled one). Rule: the right part's principled error was at most 2.81x
  // that leader (measured over 180 scans, docs/parts.md), so it always gets its restarts. 0 disables.
  double restart_skip_factor = 4.0;
  // Twist sweep: for a part with a stated cyclic symmetry, the refined pose is also tried at this
  // many evenly spaced twists about the symmetry axis within one period (one correspondence pass
  // each) and the two best polished; kept when its error is lower. The restart search, run on a
  // 64-point subset, cannot see small features such as the 8 spokes between the REAR BEARING's
  // rings, so it leaves the twist wherever the rings fit. Skipped for a candidate whose MSE is
  // above 1.5x the best so far. 0 disables.
  int twist_sweep_steps = 16;
  // Silhouette check (0 disables; the bench's figures in docs/parts.md are without it): the
  // misfit measures scan -> model only, so a cluster that is a patch of a larger part's surface
  // fits that larger model well. The candidate's posed model is projected along the view ray
  // onto the image plane; below this fraction of its points inside the cluster's own silhouette
  // (cells of silhouette_cell_m, one cell of slack), the model is larger than what the sensor
  // saw and it is flagged like a wrong scale. Occlusion (a worker's arm) can flag the right part:
  // the answer is then "unknown" and the cell scans again.
  double min_silhouette_coverage = 0.0;
  double silhouette_cell_m = 0.01;
  // Pose verdict: the best candidate's flip_probe alternative (a distinct pose, not a symmetry)
  // must have an MSE above the best's by this fraction, else the answer is "uncertain" (part
  // named, known = false, pose_ambiguous) and the reason gives both errors. The probe runs for
  // candidates within 1.5x of the best MSE so far (as the twist sweep). Negative disables the
  // probe and the verdict. Off by default for now: on the jet engine it calls the REAR BEARING
  // and the COVER ambiguous (0.5-2 % margins; cell_control_point_tests), which needs their
  // near-flip stated or judged first (docs/parts.md, issue 24). The general-set bench uses 0.10.
  double min_pose_margin = -1.0;
  KinectNoiseModel noise;
};

struct CandidateScore {
  std::string name;
  double mse_m2 = 0;        // weighted trimmed MSE at CAD size (rigid polish of the WEOPA fit), m^2
  double misfit_m2 = 0;     // mse_m2 minus expected sensor variance, >= 0 (compared with threshold)
  double scale = 1;         // model -> scan; far from 1 means "different part"
  double scaled_mse_m2 = 0; // weighted trimmed MSE of the similarity fit behind `scale`, m^2
  bool scale_flag = false;  // |scale - 1| > tolerance; a scaled fit worse than the CAD-size fit
                            // re-estimates the scale from the CAD-size optimum first
  Similarity pose;          // part frame -> scan frame (rigid, scale 1)
  int starts = 0;
  double coarse_mse_m2 = 0; // best error of the restarts (subset, few steps), m^2
  bool pruned = false;      // not refined (see IdentifyConfig::prune_factor): mse_m2 and misfit_m2
                            // then hold the bound coarse_mse_m2 / prune_factor, pose is the coarse one
  double restart_lag = 0;   // principled error / best coarse error of the candidates searched
                            // before it (0 for the first); above restart_skip_factor: no restarts
  bool restarts_skipped = false;
  bool twist_corrected = false;  // the twist sweep found a better pose than the refinement
  double twist_gain = 1;         // MSE before / after the twist sweep (1: not run or no gain)
  double silhouette_coverage = 1;  // see IdentifyConfig::min_silhouette_coverage (1: not checked)
  bool silhouette_flag = false;    // coverage below the minimum: a larger part than the cluster
  bool flip_corrected = false;     // flip_probe found a better pose than the refinement
  double pose_alternative_mse_m2 = std::numeric_limits<double>::infinity();  // flip_probe's, m^2
};

struct Identification {
  std::string part = "unknown";
  bool known = false;
  std::vector<CandidateScore> ranking;   // scale-consistent first, then by MSE
  double margin = 0;                     // (runner-up - best) / best misfit; 0 with one candidate
  // (best distinct pose of the best part - best) / best MSE; +inf when no distinct pose was found
  // (every half turn a symmetry) or the probe did not run.
  double pose_margin = std::numeric_limits<double>::infinity();
  bool pose_ambiguous = false;  // pose_margin below min_pose_margin: "uncertain"
  std::string reason;           // why not known (threshold, margin, scale, pose, empty)
};

// Fraction of `model`'s points, mapped by `model_to_scan`, whose orthographic projection along
// the ray from sensor_origin to the cluster's centroid falls in a cell (cell_m, 8-neighbourhood)
// that a cluster point projects into. 1 = the model is no larger than the silhouette seen.
// Cost O(|cluster| + |model| / stride) with at most 2000 model points tested; 0 for an empty
// cluster or model.
[[nodiscard]] double silhouette_coverage(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                                         const Points& model, const Similarity& model_to_scan, double cell_m);

// Points in the scan frame (m); sensor_origin is the camera centre in that frame (for the noise
// weights and the silhouette check). seeds (may be empty): per model, extra scan -> model starts
// from a global stage (FeatureSeeder::seeds), tried before the principled and random restarts;
// seeds[k] belongs to models[k], a shorter list leaves the rest unseeded. The seeds are computed on
// cluster as given (not strided). Cost: |models| Iterative-WEOPA runs plus one coarse fit per
// seed; never throws.
[[nodiscard]] Identification identify_cluster(
    const Points& cluster, const Eigen::Vector3d& sensor_origin,
    const std::vector<PartModel>& models, const IdentifyConfig& config,
    const std::vector<std::vector<Similarity>>& seeds = {});

// The twist sweep of identify_cluster (IdentifyConfig::twist_sweep_steps): `fit` (scan -> model,
// rigid) is tried at `steps` evenly spaced twists about the model's cyclic symmetry axis within one
// period (one correspondence pass each), the two best are polished with `rigid`, and the best
// result is returned when its error is below fit's; else `fit` itself. corrected (may be null)
// tells which. A model without cyclic symmetry, or steps < 2, returns `fit`.
// Cost (steps + 2 * rigid.max_iterations) correspondence passes over the cluster.
[[nodiscard]] WeopaResult twist_sweep(const Points& cluster, const std::vector<double>& weights, const PartModel& model,
                                      const WeopaResult& fit, const WeopaConfig& rigid, int steps, bool* corrected);

// Half-turn probe (issue 24: poses accepted flipped by 179 deg): `fit` (scan -> model, rigid) is
// also tried turned by 180 deg about each of the model's principal axes through its centroid and
// polished with `rigid`; a turn that is a symmetry of the part (modulo 5 deg / 1 cm) is skipped.
// best: the lowest error of the fit and the polished turns; alternative_mse_m2: the lowest error
// of a pose distinct from best (+inf when every turn was a symmetry), so the caller can tell a
// pose the view pins down from one it cannot. Cost <= 3 * rigid.max_iterations correspondence
// passes over the cluster.
struct FlipProbe {
  WeopaResult best;
  double alternative_mse_m2 = std::numeric_limits<double>::infinity();
  bool corrected = false;  // best is a turned pose, not `fit`
};
[[nodiscard]] FlipProbe flip_probe(const Points& cluster, const std::vector<double>& weights,
                                   const PartModel& model, const WeopaResult& fit,
                                   const WeopaConfig& rigid);

// Noise-model weights 1/sigma^2 for each point, normalised to mean 1, and the mean variance (m^2).
[[nodiscard]] std::vector<double> noise_weights(const Points& cluster, const Eigen::Vector3d& sensor_origin,
                                                const KinectNoiseModel& noise, double* mean_variance_m2);

}  // namespace hybridcell::parts
