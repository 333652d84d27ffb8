#include "hybridcell/cell/control_point_scan.hpp"

#include <algorithm>

namespace hybridcell::cell {

MergedScan merge_sensor_frames(const std::vector<parts::ScanFile>& frames, std::size_t sensors) {
  MergedScan m;
  std::vector<Eigen::Vector3d> seen;
  for (const parts::ScanFile& f : frames) {
    bool repeat = false;
    for (const Eigen::Vector3d& o : seen) repeat = repeat || (o - f.sensor_origin).norm() < 1e-3;
    if (repeat) continue;
    seen.push_back(f.sensor_origin);
    m.points.insert(m.points.end(), f.points.begin(), f.points.end());
  }
  if (seen.size() != sensors) {
    m.error = "frames from " + std::to_string(seen.size()) + " viewpoints, " + std::to_string(sensors) + " sensors configured";
    m.points.clear();
    return m;
  }
  for (const Eigen::Vector3d& o : seen) m.origin += o / static_cast<double>(seen.size());
  return m;
}

Eigen::Vector3d roi_margin(const ControlPointConfig& cp, double part_radius_m) {
  if (cp.role == "bin") return {0.5, 0.5, 0.05};
  // Only as wide as the awaited part needs: the table's clutter lies 0.12 m beside the region
  // and would join a part's cluster.
  const double half = 0.5 * (cp.region_max_m - cp.region_min_m).head<2>().minCoeff();
  const double xy = std::max(0.05, part_radius_m - half + 0.05);
  return {xy, xy, 0.05};
}

parts::SegmentationConfig control_point_segmentation(const ControlPointConfig& cp, double part_radius_m) {
  double range_m = 0;
  for (const DepthSensorConfig& d : cp.sensors) range_m = std::max(range_m, (d.position_m - cp.anchor_m).norm());
  parts::SegmentationConfig sc = parts::segmentation_for_range(range_m);
  sc.use_roi = true;
  sc.roi_min = cp.region_min_m - roi_margin(cp, part_radius_m);
  sc.roi_max = cp.region_max_m + roi_margin(cp, part_radius_m);
  sc.min_cluster_points = 200;
  // Both hold the big parts too (FRONT SHROUD SAFETY, SHELL, SHROUD: 0.5-0.7 m across); a
  // larger cluster than the largest part is the worker or a merge, which the watches' agreement
  // and identification handle.
  sc.max_extent_m = 0.9;
  return sc;
}

parts::ModelBuild cell_models(const parts::PartSet& set) { return parts::build_models(set, {}, 6000, 0.0035); }

parts::ModelBuild cell_pose_models(const parts::PartSet& set) { return parts::build_models(set, {}, 6000, 0.0045); }

parts::IdentifyConfig cell_identify_config() {
  parts::IdentifyConfig c;
  c.min_silhouette_coverage = 0.8;
  return c;
}

parts::IdentifyConfig cell_pose_config() { return parts::IdentifyConfig{}; }

}  // namespace hybridcell::cell
