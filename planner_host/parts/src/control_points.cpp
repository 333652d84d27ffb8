#include "hybridcell/parts/control_points.hpp"

#include <cmath>
#include <cstdio>

namespace hybridcell::parts {
namespace {

constexpr double kDeg = 180.0 / M_PI;

Points in_region(const std::vector<Points>& clusters, const Region& r, std::vector<Eigen::Vector3d>& centres,
                 std::vector<std::size_t>& which) {
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const Eigen::Vector3d c = centroid(clusters[i]);
    if (r.contains(c)) {
      centres.push_back(c);
      which.push_back(i);
    }
  }
  return {};
}

std::string fmt(const char* f, double v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

Cp1Event detect_taken_part(const std::vector<Points>& before, const std::vector<Points>& after,
                           const Eigen::Vector3d& sensor_origin, const std::vector<PartModel>& models,
                           const IdentifyConfig& id_config, const Cp1Config& config) {
  std::vector<Eigen::Vector3d> cb, ca;
  std::vector<std::size_t> ib, ia;
  (void)in_region(before, config.bin, cb, ib);
  (void)in_region(after, config.bin, ca, ia);
  std::vector<std::size_t> vanished;
  for (std::size_t i = 0; i < cb.size(); ++i) {
    bool still_there = false;
    for (const auto& c : ca) still_there = still_there || (c - cb[i]).norm() < config.same_cluster_m;
    if (!still_there) vanished.push_back(i);
  }
  Cp1Event e;
  if (vanished.empty()) {
    e.message = "control point 1: no part left the bin region";
    return e;
  }
  if (vanished.size() > 1) {
    e.kind = Cp1Kind::kSeveralTaken;
    e.message = "control point 1: " + std::to_string(vanished.size()) + " parts left the bin region at once";
    return e;
  }
  e.kind = Cp1Kind::kPartTaken;
  e.position = cb[vanished.front()];
  e.identification = identify_cluster(before[ib[vanished.front()]], sensor_origin, models, id_config);
  e.message = "control point 1: human took " + e.identification.part;
  return e;
}

Cp1Event identify_in_hand(const std::vector<Points>& clusters, const Eigen::Vector3d& hand,
                          const Eigen::Vector3d& sensor_origin, const std::vector<PartModel>& models,
                          const IdentifyConfig& id_config, const Cp1Config& config) {
  Cp1Event e;
  double best = config.hand_radius_m;
  std::size_t pick = clusters.size();
  for (std::size_t i = 0; i < clusters.size(); ++i) {
    const double d = (centroid(clusters[i]) - hand).norm();
    if (d < best) { best = d; pick = i; }
  }
  if (pick == clusters.size()) {
    e.message = "control point 1: nothing in the hand region";
    return e;
  }
  e.kind = Cp1Kind::kPartInHand;
  e.position = centroid(clusters[pick]);
  e.identification = identify_cluster(clusters[pick], sensor_origin, models, id_config);
  e.message = "control point 1: human holds " + e.identification.part;
  return e;
}

Cp2Decision check_placement(const Identification& placed, const std::string& expected_part,
                            const Similarity& required, const Symmetry& symmetry, const Cp2Config& cfg) {
  Cp2Decision d;
  if (!placed.known || placed.ranking.empty()) {
    d.message = "wait: the part at control point 2 is not recognised (" + placed.reason + ")";
    d.corrections.push_back("place " + expected_part + " at control point 2");
    return d;
  }
  if (placed.part != expected_part) {
    d.message = "wait: this is " + placed.part + ", the robot needs " + expected_part;
    d.corrections.push_back("replace " + placed.part + " with " + expected_part);
    return d;
  }
  d.measured_pose = placed.ranking.front().pose;
  const Eigen::Matrix3d& rm = d.measured_pose.rotation;
  const Eigen::Matrix3d target = closest_symmetric(rm, required.rotation, symmetry);
  d.rotation_error_rad = rotation_error_rad(rm, required.rotation, symmetry);
  d.position_error_m = translation_error_m(d.measured_pose, required, symmetry);

  // World-frame rotation that takes the part from where it is to where it must be.
  const Eigen::AngleAxisd fix(target * rm.transpose());
  const Eigen::Vector3d up = cfg.up.normalized();
  if (d.rotation_error_rad > cfg.orientation_tolerance_rad) {
    const double deg = std::round(fix.angle() * kDeg / 5.0) * 5.0;
    const double along_up = fix.axis().dot(up);
    if (std::abs(along_up) > std::cos(cfg.vertical_axis_cone_rad)) {
      // Positive about +up is counter-clockwise seen from above.
      d.corrections.push_back(fmt("rotate %.0f degrees about the vertical axis", deg) +
                              (along_up > 0 ? " (counter-clockwise seen from above)" : " (clockwise seen from above)"));
    } else if (fix.angle() > 150.0 / kDeg) {
      d.corrections.push_back(kTurnUpsideDown);
    } else {
      d.corrections.push_back(fmt("tilt the part by %.0f degrees so it lies flat as shown", deg));
    }
  }
  // Rotating about the symmetry centre leaves it in place, so the move is the centres' offset.
  const Eigen::Vector3d delta = required.apply(symmetry.center) - d.measured_pose.apply(symmetry.center);
  const Eigen::Vector3d toward = (cfg.toward_robot - cfg.toward_robot.dot(up) * up).normalized();
  const Eigen::Vector3d left = up.cross(toward);  // left as seen by a person facing the robot
  const double fwd = delta.dot(toward), side = delta.dot(left);
  if (d.position_error_m > cfg.position_tolerance_m) {
    if (std::abs(fwd) >= 0.005)
      d.corrections.push_back(fmt("move %.0f cm ", std::max(1.0, std::round(std::abs(fwd) * 100))) +
                              (fwd > 0 ? "toward the robot" : "away from the robot"));
    if (std::abs(side) >= 0.005)
      d.corrections.push_back(fmt("move %.0f cm ", std::max(1.0, std::round(std::abs(side) * 100))) +
                              (side > 0 ? "to the left" : "to the right"));
  }
  // The robot grasps the part as the measured pose says. Of the poses the symmetry makes
  // indistinguishable, report the one closest to the required pose: a flip-symmetric disc
  // estimated upside down would otherwise be grasped from below the table.
  const Eigen::Vector3d centre = d.measured_pose.apply(symmetry.center);
  const Eigen::Matrix3d canonical = closest_symmetric(required.rotation, rm, symmetry);
  d.measured_pose.rotation = canonical;
  d.measured_pose.translation = centre - d.measured_pose.scale * (canonical * symmetry.center);
  if (d.rotation_error_rad <= cfg.orientation_tolerance_rad && d.position_error_m <= cfg.position_tolerance_m) {
    d.action = Cp2Action::kPickAndPlace;
    d.message = "pick and place";
    d.corrections.clear();
    return d;
  }
  d.message = "wait:";
  for (std::size_t i = 0; i < d.corrections.size(); ++i) d.message += (i ? ", " : " ") + d.corrections[i];
  return d;
}

}  // namespace hybridcell::parts
