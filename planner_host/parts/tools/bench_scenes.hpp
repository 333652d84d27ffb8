// Random control-point scenes for the registration benchmark: one look-alike part resting on the
// table (random stable side, yaw and position), clutter boxes, a virtual Kinect at a given range.
#pragma once

#include <cstdint>
#include <vector>

#include "hybridcell/parts/part_set.hpp"
#include "hybridcell/scanner/virtual_kinect.hpp"

namespace hybridcell::bench {

struct SceneSpec {
  double range_m = 0.8;             // camera to part distance
  double elevation_rad = 0.9;       // camera above the table plane
  int clutter = 2;                  // boxes around the part (partial occlusion, extra clusters)
  int frames = 1;                   // depth frames rendered (for scan refinement)
  bool any_orientation = false;     // uniform random rotation before resting on the table (parts
                                    // of the general set have no preferred side)
};

struct RenderedScene {
  std::vector<scanner::Scan> frames;     // independent noise per frame, same static scene
  parts::Similarity truth;               // part frame -> world
  Eigen::Vector3d part_centre = Eigen::Vector3d::Zero();
};

class SceneMaker {
 public:
  SceneMaker() : kinect_(scanner::ScannerConfig{}) {}
  [[nodiscard]] RenderedScene make(const parts::TriangleMesh& part, const SceneSpec& spec, std::uint64_t seed) const;

 private:
  scanner::VirtualKinect kinect_;
  parts::TriangleMesh table_ = parts::make_box(Eigen::Vector3d(1.2, 1.2, 0.02));
  parts::TriangleMesh clutter_ = parts::make_box(Eigen::Vector3d(0.05, 0.04, 0.06));
};

// Picks the cluster nearest `centre` (the benchmark knows where it put the part).
[[nodiscard]] const parts::Points* nearest_cluster(const std::vector<parts::Points>& clusters,
                                                   const Eigen::Vector3d& centre, double max_distance_m);

}  // namespace hybridcell::bench
