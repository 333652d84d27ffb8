#include "hybridcell/world/scan_scene.hpp"

#include <random>

#include "hybridcell/parts/depth_image.hpp"
#include "hybridcell/verify/truth_log.hpp"

namespace hybridcell::world {
namespace {

constexpr int kCapsuleSegments = 10;

parts::Similarity at(const Eigen::Vector3d& t) {
  parts::Similarity s;
  s.translation = t;
  return s;
}

// A cylinder mesh from a to b (body segments for the depth sensors).
parts::TriangleMesh capsule_mesh(const verify::BodyCapsule& c) {
  const Eigen::Vector3d d = c.b - c.a;
  const double len = std::max(d.norm(), 1e-3);
  parts::TriangleMesh m = parts::make_cylinder(c.radius_m, len, kCapsuleSegments);
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(),
                                                                  d.norm() > 1e-6 ? d : Eigen::Vector3d::UnitZ());
  parts::Similarity pose;
  pose.rotation = q.toRotationMatrix();
  pose.translation = c.a;
  for (auto& v : m.vertices) v = pose.apply(v);
  return m;
}

}  // namespace

ScanScene::ScanScene(const WorldConfig& config, std::uint64_t seed)
    : config_(config),
      robot_table_(parts::make_box(config.table_size_m)),
      bin_table_(parts::make_box(Eigen::Vector3d(1.6, 1.2, 0.04))),
      clutter_(parts::make_box(Eigen::Vector3d(0.08, 0.05, 0.06))) {
  // Clutter: a few tool-box-sized objects on the robot's table beside control point 2, outside
  // its region (a real table is never empty; segmentation must cope).
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Eigen::Vector3d& lo = config.cp2.region_min_m;
  const Eigen::Vector3d& hi = config.cp2.region_max_m;
  for (int i = 0; i < 2; ++i) {
    const double x = lo.x() + (hi.x() - lo.x()) * uni(rng);
    const double y = i == 0 ? lo.y() - 0.12 : hi.y() + 0.12;
    clutter_poses_.push_back(resting_pose(clutter_, Eigen::AngleAxisd(2 * M_PI * uni(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix(),
                                          {x, y}, config.table_center_m.z() + config.table_size_m.z() / 2));
  }
}

const ControlPointConfig* ScanScene::cp(const std::string& name) const {
  if (name == "cp1") return &config_.cp1;
  if (name == "cp2") return &config_.cp2;
  return nullptr;
}

std::vector<scanner::SceneObject> ScanScene::objects(const std::vector<PartState>& parts, const humans::Pose* worker,
                                                     std::vector<parts::TriangleMesh>* scratch) const {
  std::vector<scanner::SceneObject> out;
  out.push_back({&robot_table_, at(config_.table_center_m), 0});
  out.push_back({&bin_table_, at(config_.cp1.surface_m - Eigen::Vector3d(0, 0, 0.02)), 0});
  for (const auto& c : clutter_poses_) out.push_back({&clutter_, c, 0});
  scratch->clear();
  scratch->reserve(verify::kBodyCapsules);
  if (worker != nullptr) {
    for (const verify::BodyCapsule& c : verify::body_capsules(*worker)) scratch->push_back(capsule_mesh(c));
    for (const auto& m : *scratch) out.push_back({&m, parts::Similarity{}, -2});
  }
  int label = 1;
  for (const PartState& p : parts) {
    parts::Similarity pose = p.pose;
    if (p.where == Where::kGripper) continue;  // the robot's gripper is outside both views
    if (p.where == Where::kHand) {
      if (worker == nullptr) continue;
      // Carried with its footprint centre just in front of the right hand.
      const Eigen::Vector3d hand = (*worker)[hw::index(hw::Joint::kHandRight)];
      const Eigen::Vector3d centre = pose.rotation * parts::bounding_box(p.mesh->vertices).center();
      pose.translation = hand - centre;
    }
    out.push_back({p.mesh, pose, label++});
  }
  return out;
}

std::vector<ScanFrame> ScanScene::render(const std::string& name, int frames, const std::vector<PartState>& parts,
                                         const humans::Pose* worker, std::uint64_t seed) const {
  const ControlPointConfig* c = cp(name);
  if (c == nullptr) return {};
  std::vector<parts::TriangleMesh> scratch;
  const std::vector<scanner::SceneObject> objs = objects(parts, worker, &scratch);
  const scanner::VirtualKinect kinect{scanner::ScannerConfig{}};
  std::vector<ScanFrame> out;
  for (int f = 0; f < frames; ++f) {
    // Sensor-major within a frame, each with its own noise: what a station of several Kinects
    // triggered together delivers.
    for (std::size_t k = 0; k < c->sensors.size(); ++k) {
      const DepthSensorPose& s = c->sensors[k];
      const Eigen::Isometry3d camera = parts::look_at(s.position_m, s.look_at_m, Eigen::Vector3d::UnitZ());
      const scanner::Scan scan = kinect.render(objs, camera, (seed * 1000 + static_cast<std::uint64_t>(f)) * 8 + k);
      out.push_back({scanner::pcd_bytes(scan.points, s.position_m), scan.points.size()});
    }
  }
  return out;
}

scanner::Scan ScanScene::render_ideal(const std::string& name, const std::vector<PartState>& parts,
                                      const humans::Pose* worker) const {
  const ControlPointConfig* c = cp(name);
  if (c == nullptr) return {};
  std::vector<parts::TriangleMesh> scratch;
  const std::vector<scanner::SceneObject> objs = objects(parts, worker, &scratch);
  scanner::ScannerConfig cfg;
  cfg.add_noise = false;
  scanner::Scan merged;
  for (const DepthSensorPose& s : c->sensors) {
    const Eigen::Isometry3d camera = parts::look_at(s.position_m, s.look_at_m, Eigen::Vector3d::UnitZ());
    scanner::Scan one = scanner::VirtualKinect(cfg).render(objs, camera, 1);
    if (merged.points.empty()) {
      merged = std::move(one);
      continue;
    }
    merged.points.insert(merged.points.end(), one.points.begin(), one.points.end());
    merged.point_labels.insert(merged.point_labels.end(), one.point_labels.begin(), one.point_labels.end());
  }
  return merged;
}

}  // namespace hybridcell::world
