// The general part set of bench_registration (issue 24): parts nobody tuned for
// (data/parts_general/set.json: OpenSCAD examples and generated parts with their look-alikes),
// random-pose virtual Kinect scans, Iterative-WEOPA (identify_cluster) against the PCL feature
// baseline (FPFH + SampleConsensusPrerejective + point-to-plane ICP) on the same scans.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hybridcell/parts/feature_seeds.hpp"
#include "hybridcell/parts/identify.hpp"

namespace hybridcell::bench {

struct GeneralBenchOptions {
  std::string set_path = "data/parts_general/set.json";
  int trials = 15;  // random poses per part and range
  std::vector<double> ranges = {0.8, 1.6};
  std::uint64_t seed = 2024;
  bool baseline = true;         // run the feature baseline on every scan
  bool seeds = true;            // FPFH global stage seeding identify_cluster (feature_seeds.hpp)
  parts::FeatureSeedConfig seed_config;
  std::string half = "report";  // the half whose scans the gen_* figures count; "tune" or "all"
  bool verbose = false;
  parts::IdentifyConfig identify;
};

// Runs the benchmark, printing per-range tables; returns the gen_* / base_* JSON keys, or
// {"gen_error": "..."} naming the set file and the problem. Never throws on bad input.
[[nodiscard]] nlohmann::json run_general_bench(const GeneralBenchOptions& options);

}  // namespace hybridcell::bench
