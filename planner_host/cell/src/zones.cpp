#include "hybridcell/cell/zones.hpp"

#include <algorithm>

namespace hybridcell::cell {

Box2 robot_table_zone(const CellConfig& config) {
  const Eigen::Vector3d half = config.table_size_m / 2;
  Box2 z;
  z.min_m = config.table_center_m - half - Eigen::Vector3d(kTableZoneSideM, kTableZoneSideM, 0);
  z.max_m =
      config.table_center_m + half + Eigen::Vector3d(kTableZoneRobotSideM, kTableZoneSideM, 0);
  return z;
}

Box2 cell_outline(const CellConfig& config) {
  const Box2 table = robot_table_zone(config);
  Box2 o;
  o.min_m = config.cp1.region_min_m.cwiseMin(table.min_m) -
            Eigen::Vector3d(kOutlineMarginM, kOutlineMarginM, 0);
  o.max_m = config.robot_base_m.cwiseMax(table.max_m) +
            Eigen::Vector3d(kOutlineMarginM, kOutlineMarginM, 0);
  return o;
}

bool human_in_zone(const protocol::HumanSpheres& hs, const Box2& zone) {
  for (std::size_t h = 0; h < hs.human_count; ++h) {
    for (std::size_t k = 0; k < hs.humans[h].sphere_count; ++k) {
      const auto& s = hs.humans[h].spheres[k];
      const double x = s.x, y = s.y, r = s.radius;
      if (x + r > zone.min_m.x() && x - r < zone.max_m.x() && y + r > zone.min_m.y() &&
          y - r < zone.max_m.y()) {
        return true;
      }
    }
  }
  return false;
}

double nearest_human_m(const protocol::HumanSpheres& hs, const ControlPointConfig& cp) {
  double best = 1e9;
  for (std::size_t h = 0; h < hs.human_count; ++h) {
    for (std::size_t k = 0; k < hs.humans[h].sphere_count; ++k) {
      const auto& s = hs.humans[h].spheres[k];
      const Eigen::Vector3d c(s.x, s.y, s.z);
      best =
          std::min(best, (cp.region_min_m - c).cwiseMax(c - cp.region_max_m).cwiseMax(0.0).norm());
    }
  }
  return best;
}

display::Polyline2 rect(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}, {lo.x(), lo.y()}};
}

}  // namespace hybridcell::cell
