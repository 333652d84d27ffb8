#include "bench_scenes.hpp"

#include <cmath>
#include <random>

namespace hybridcell::bench {

RenderedScene SceneMaker::make(const parts::TriangleMesh& part, const SceneSpec& spec, std::uint64_t seed) const {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  RenderedScene s;
  // Stable sides of a disc-like part: either face down.
  Eigen::Matrix3d base = uni(rng) < 0.5
                             ? Eigen::Matrix3d::Identity()
                             : Eigen::Matrix3d(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()));
  if (spec.any_orientation) {
    std::normal_distribution<double> gauss(0.0, 1.0);
    base = Eigen::Quaterniond(gauss(rng), gauss(rng), gauss(rng), gauss(rng))
               .normalized()
               .toRotationMatrix();
  }
  const Eigen::Vector2d xy(0.1 * (uni(rng) - 0.5), 0.1 * (uni(rng) - 0.5));
  s.truth = scanner::rest_on_table(part, base, 2 * M_PI * uni(rng), xy, 0.0);
  s.part_centre = s.truth.apply(parts::bounding_box(part.vertices).center());
  parts::Similarity table_pose;
  table_pose.translation = Eigen::Vector3d(0, 0, -0.01);
  std::vector<scanner::SceneObject> objects = {{&table_, table_pose, 0}, {&part, s.truth, 1}};
  const double radius = 0.5 * parts::bounding_box(part.vertices).size().head<2>().norm();
  for (int c = 0; c < spec.clutter; ++c) {
    const double a = 2 * M_PI * uni(rng), r = radius + 0.05 + 0.1 * uni(rng);
    const Eigen::Vector2d cxy = xy + r * Eigen::Vector2d(std::cos(a), std::sin(a));
    objects.push_back({&clutter_, scanner::rest_on_table(clutter_, Eigen::Matrix3d::Identity(), uni(rng), cxy, 0.0), 2 + c});
  }
  const double az = 2 * M_PI * uni(rng);
  const Eigen::Vector3d target = s.part_centre;
  const Eigen::Vector3d eye = target + spec.range_m * Eigen::Vector3d(std::cos(spec.elevation_rad) * std::cos(az),
                                                                      std::cos(spec.elevation_rad) * std::sin(az),
                                                                      std::sin(spec.elevation_rad));
  const Eigen::Isometry3d cam = parts::look_at(eye, target, Eigen::Vector3d::UnitZ());
  for (int f = 0; f < std::max(1, spec.frames); ++f) s.frames.push_back(kinect_.render(objects, cam, seed * 1000 + static_cast<std::uint64_t>(f)));
  return s;
}

const parts::Points* nearest_cluster(const std::vector<parts::Points>& clusters, const Eigen::Vector3d& centre,
                                     double max_distance_m) {
  const parts::Points* best = nullptr;
  double best_d = max_distance_m;
  for (const auto& c : clusters) {
    const double d = (parts::centroid(c) - centre).norm();
    if (d < best_d) { best_d = d; best = &c; }
  }
  return best;
}

}  // namespace hybridcell::bench
