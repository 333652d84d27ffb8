#include "hybridcell/motion/cell_scene.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <cmath>

#include "hybridcell/planning/collision.hpp"
#include "hybridcell/safety/kinematics.hpp"

namespace hybridcell::motion {

namespace {

using Object = fcl::CollisionObjectd;
using GeomPtr = std::shared_ptr<fcl::CollisionGeometryd>;

enum class Kind { kTable, kFloor, kAssembled, kCp2, kBox };

struct Obstacle {
  std::unique_ptr<Object> obj;
  std::string name;
  Kind kind;
};

GeomPtr make_bvh(const planning::Mesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> v(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> t;
  t.reserve(mesh.triangles.size());
  for (const planning::Triangle& tri : mesh.triangles) t.emplace_back(tri[0], tri[1], tri[2]);
  model->beginModel();
  model->addSubModel(v, t);
  model->endModel();
  return model;
}

fcl::Transform3d segment_pose(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  fcl::Transform3d tf = fcl::Transform3d::Identity();
  tf.translation() = 0.5 * (a + b);
  const Eigen::Vector3d d = b - a;
  if (d.norm() > 1e-12) {
    tf.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d).toRotationMatrix();
  }
  return tf;
}

bool overlap(Object& a, Object& b) {
  if (!a.getAABB().overlap(b.getAABB())) return false;
  fcl::CollisionRequestd request;
  fcl::CollisionResultd result;
  return fcl::collide(&a, &b, request, result) > 0;
}

}  // namespace

struct CellScene::Impl {
  CellLayout layout;
  safety::RobotModel robot;
  SceneConfig config;
  double contact_tolerance_m = 0;
  std::vector<std::string> names;    // manifest part names
  std::vector<GeomPtr> part_geom;    // full meshes
  std::vector<GeomPtr> part_shrunk;  // inward copies for tolerant contact checks
  std::vector<double> top_z, radius;
  std::vector<std::vector<Eigen::Vector3d>> vertices;  // part frame, for the held part's extent
  double held_extent = 0;
  std::vector<Eigen::Isometry3d> assembled_pose;  // cell frame
  std::vector<Obstacle> obstacles;
  std::vector<std::unique_ptr<Object>> links;  // joint_count + 1; the last one is the gripper
  int held = -1;
  Eigen::Isometry3d tool_T_part = Eigen::Isometry3d::Identity();
  std::unique_ptr<Object> held_full, held_shrunk;
  safety::RobotPose pose;

  int find(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  void remove(Kind kind) {
    std::erase_if(obstacles, [kind](const Obstacle& o) { return o.kind == kind; });
  }
  void add(GeomPtr geom, const Eigen::Isometry3d& where, std::string name, Kind kind) {
    auto obj = std::make_unique<Object>(std::move(geom), fcl::Transform3d(where.matrix()));
    obj->computeAABB();
    obstacles.push_back({std::move(obj), std::move(name), kind});
  }
  // Places the link and held-part objects for the posture in `pose`.
  void place_robot();
};

void CellScene::Impl::place_robot() {
  const std::size_t n = robot.joint_count;
  for (std::size_t k = 0; k <= n; ++k) {
    Eigen::Vector3d a = pose.capsules[k].a, b = pose.capsules[k].b;
    if (k == n) {  // the gripper body ends finger_length_m short of the tool point
      const Eigen::Vector3d d = b - a;
      b = a + d * (1.0 - config.finger_length_m / d.norm());
    }
    links[k]->setTransform(segment_pose(a, b));
    links[k]->computeAABB();
  }
  if (held >= 0) {
    Eigen::Isometry3d tool = Eigen::Isometry3d::Identity();
    tool.linear() = pose.joint_rotation[n - 1];
    tool.translation() = pose.tool_point;
    const fcl::Transform3d tf((tool * tool_T_part).matrix());
    held_full->setTransform(tf);
    held_full->computeAABB();
    held_shrunk->setTransform(tf);
    held_shrunk->computeAABB();
  }
}

CellScene::CellScene() : impl_(std::make_unique<Impl>()) {}
CellScene::~CellScene() = default;

std::unique_ptr<CellScene> CellScene::create(const CellLayout& layout,
                                             const planning::Manifest& manifest,
                                             const safety::RobotModel& robot,
                                             const SceneConfig& config, std::string* error) {
  const std::size_t n = robot.joint_count;
  if (n < 1 || n > safety::kMaxRobotJoints) {
    *error = "robot model has no joints (not finalized?)";
    return nullptr;
  }
  if (layout.home_joint_count != n) {
    *error = "cell config: robot.home_q_rad has " + std::to_string(layout.home_joint_count) +
             " values, the robot has " + std::to_string(n) + " joints";
    return nullptr;
  }
  const Eigen::Vector3d tool_dir = robot.tool_offset.normalized();
  if (!(robot.tool_offset.norm() > config.finger_length_m) || std::abs(tool_dir.x() - 1.0) > 1e-9) {
    *error =
        "robot tool offset must lie along the last joint's x axis and be longer than the "
        "finger length";
    return nullptr;
  }
  if (!(config.gripper_radius_m > 0) || !(config.finger_length_m >= 0) ||
      !(config.link_padding_m >= 0) ||
      !std::isfinite(config.gripper_radius_m + config.finger_length_m + config.link_padding_m)) {
    *error = "scene config: gripper_radius_m must be > 0, finger_length_m and link_padding_m >= 0";
    return nullptr;
  }
  std::unique_ptr<CellScene> scene(new CellScene());
  Impl& s = *scene->impl_;
  s.layout = layout;
  s.robot = robot;
  s.config = config;
  s.contact_tolerance_m = manifest.contact_tolerance_m;
  for (const planning::PartSpec& p : manifest.parts) {
    if (p.mesh.empty()) {
      *error = "manifest part '" + p.name + "' has no mesh loaded";
      return nullptr;
    }
    s.names.push_back(p.name);
    s.part_geom.push_back(make_bvh(p.mesh));
    s.part_shrunk.push_back(
        make_bvh(planning::shrink_mesh(p.mesh, 2.0 * manifest.contact_tolerance_m)));
    double top = -1e300, r = 0;
    for (const Eigen::Vector3d& v : p.mesh.vertices) {
      top = std::max(top, v.z());
      r = std::max(r, v.head<2>().norm());
    }
    s.vertices.push_back(p.mesh.vertices);
    s.top_z.push_back(top);
    s.radius.push_back(r);
    s.assembled_pose.push_back(layout.fixture_pose * p.pose);
  }
  const Eigen::Vector3d half = 0.5 * layout.table_size_m;
  Eigen::Isometry3d table = Eigen::Isometry3d::Identity();
  table.translation() = layout.table_center_m;
  s.add(std::make_shared<fcl::Boxd>(2.0 * half), table, "table", Kind::kTable);
  Eigen::Isometry3d floor = Eigen::Isometry3d::Identity();
  floor.translation() =
      Eigen::Vector3d(layout.base_position_m.x(), layout.base_position_m.y(), -0.5);
  s.add(std::make_shared<fcl::Boxd>(20.0, 20.0, 1.0), floor, "floor", Kind::kFloor);
  for (std::size_t k = 0; k <= n; ++k) {
    GeomPtr g;
    const double len = robot.link_length_m[k];
    if (k == n) {
      g = std::make_shared<fcl::Cylinderd>(config.gripper_radius_m, len - config.finger_length_m);
    } else if (len < 1e-9) {
      g = std::make_shared<fcl::Sphered>(robot.link_radius_m[k] + config.link_padding_m);
    } else {
      g = std::make_shared<fcl::Capsuled>(robot.link_radius_m[k] + config.link_padding_m, len);
    }
    s.links.push_back(std::make_unique<Object>(g));
  }
  return scene;
}

bool CellScene::set_assembled(const std::vector<std::string>& parts, std::string* error) {
  std::vector<int> idx;
  for (const std::string& p : parts) {
    const int i = impl_->find(p);
    if (i < 0) {
      *error = "unknown part '" + p + "' in the assembled set";
      return false;
    }
    idx.push_back(i);
  }
  impl_->remove(Kind::kAssembled);
  for (int i : idx) {
    const auto u = static_cast<std::size_t>(i);
    impl_->add(impl_->part_geom[u], impl_->assembled_pose[u], "assembled " + impl_->names[u],
               Kind::kAssembled);
  }
  return true;
}

bool CellScene::set_part_at_cp2(const std::string& part, const Eigen::Isometry3d& pose,
                                std::string* error) {
  impl_->remove(Kind::kCp2);
  if (part.empty()) return true;
  const int i = impl_->find(part);
  if (i < 0 || !pose.matrix().allFinite()) {
    *error = i < 0 ? "unknown part '" + part + "' at control point 2" : "CP2 pose is not finite";
    return false;
  }
  impl_->add(impl_->part_geom[static_cast<std::size_t>(i)], pose, "part at CP2 " + part,
             Kind::kCp2);
  return true;
}

bool CellScene::attach(const std::string& part, const Eigen::Isometry3d& tool_T_part,
                       std::string* error) {
  impl_->held = -1;
  impl_->held_full.reset();
  impl_->held_shrunk.reset();
  if (part.empty()) return true;
  const int i = impl_->find(part);
  if (i < 0 || !tool_T_part.matrix().allFinite()) {
    *error = i < 0 ? "unknown part '" + part + "' to attach" : "grasp transform is not finite";
    return false;
  }
  impl_->held = i;
  impl_->tool_T_part = tool_T_part;
  impl_->held_full = std::make_unique<Object>(impl_->part_geom[static_cast<std::size_t>(i)]);
  impl_->held_shrunk = std::make_unique<Object>(impl_->part_shrunk[static_cast<std::size_t>(i)]);
  impl_->held_extent = 0;
  for (const Eigen::Vector3d& v : impl_->vertices[static_cast<std::size_t>(i)]) {
    impl_->held_extent = std::max(impl_->held_extent, (tool_T_part * v).norm());
  }
  return true;
}

bool CellScene::add_box(const std::string& name, const Eigen::Isometry3d& pose,
                        const Eigen::Vector3d& half_extents_m, std::string* error) {
  if (!half_extents_m.allFinite() || !(half_extents_m.minCoeff() > 0) ||
      !pose.matrix().allFinite()) {
    *error = "box '" + name + "': half extents must be finite and > 0, pose finite";
    return false;
  }
  impl_->add(std::make_shared<fcl::Boxd>(2.0 * half_extents_m), pose, "box " + name, Kind::kBox);
  return true;
}

void CellScene::clear_boxes() { impl_->remove(Kind::kBox); }

bool CellScene::in_collision(const JointArray& q, ContactReport* why, bool tolerant_held) {
  Impl& s = *impl_;
  const std::size_t n = s.robot.joint_count;
  for (std::size_t j = 0; j < n; ++j) {
    if (!std::isfinite(q[j])) {
      if (why != nullptr) *why = {"joint " + std::to_string(j + 1), "non-finite posture"};
      return true;
    }
  }
  safety::forward_kinematics(s.robot, q, &s.pose);
  s.place_robot();
  const auto report = [why](std::string a, const std::string& b) {
    if (why != nullptr) *why = {std::move(a), b};
    return true;
  };
  for (Obstacle& o : s.obstacles) {
    for (std::size_t k = 0; k <= n; ++k) {
      if (o.kind == Kind::kFloor && k < 2) continue;  // the base stands on the floor
      if (o.kind == Kind::kCp2 && k == n) continue;   // the gripper takes that part
      if (overlap(*s.links[k], *o.obj)) {
        return report(k == n ? "gripper" : "link " + std::to_string(k), o.name);
      }
    }
    if (s.held >= 0) {
      Object& h = tolerant_held ? *s.held_shrunk : *s.held_full;
      if (overlap(h, *o.obj))
        return report("held part " + s.names[static_cast<std::size_t>(s.held)], o.name);
    }
  }
  if (s.held >= 0) {
    for (std::size_t k = 0; k < n; ++k) {  // every link but the gripper holding it
      if (overlap(*s.held_full, *s.links[k])) {
        return report("held part " + s.names[static_cast<std::size_t>(s.held)],
                      "link " + std::to_string(k));
      }
    }
  }
  return false;
}

bool CellScene::held_part_overlaps_assembly(const JointArray& q) {
  Impl& s = *impl_;
  if (s.held < 0) return false;
  safety::forward_kinematics(s.robot, q, &s.pose);
  s.place_robot();
  for (Obstacle& o : s.obstacles) {
    if (o.kind == Kind::kAssembled && overlap(*s.held_shrunk, *o.obj)) return true;
  }
  return false;
}

Eigen::Isometry3d CellScene::tool_pose(const JointArray& q) const {
  safety::RobotPose pose;
  safety::forward_kinematics(impl_->robot, q, &pose);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = pose.joint_rotation[impl_->robot.joint_count - 1];
  t.translation() = pose.tool_point;
  return t;
}

bool CellScene::assembled_pose(const std::string& part, Eigen::Isometry3d* pose) const {
  const int i = impl_->find(part);
  if (i < 0) return false;
  *pose = impl_->assembled_pose[static_cast<std::size_t>(i)];
  return true;
}

bool CellScene::part_top_z(const std::string& part, double* top_m) const {
  const int i = impl_->find(part);
  if (i < 0) return false;
  *top_m = impl_->top_z[static_cast<std::size_t>(i)];
  return true;
}

bool CellScene::part_radius(const std::string& part, double* radius_m) const {
  const int i = impl_->find(part);
  if (i < 0) return false;
  *radius_m = impl_->radius[static_cast<std::size_t>(i)];
  return true;
}

double CellScene::insertion_clearance_m(const std::string& part,
                                        const std::vector<std::string>& assembled,
                                        const Eigen::Vector3d& dir) const {
  const int i = impl_->find(part);
  if (i < 0) return 0.0;
  // Height is measured against dir: h(v) = -dir . v grows away from the assembly.
  const auto height = [&](int k, const Eigen::Vector3d& v) {
    return -dir.dot(impl_->assembled_pose[static_cast<std::size_t>(k)] * v);
  };
  double part_low = 1e300, top = -1e300;
  for (const Eigen::Vector3d& v : impl_->vertices[static_cast<std::size_t>(i)]) {
    part_low = std::min(part_low, height(i, v));
  }
  for (const std::string& name : assembled) {
    const int k = impl_->find(name);
    if (k < 0 || k == i) continue;
    for (const Eigen::Vector3d& v : impl_->vertices[static_cast<std::size_t>(k)]) {
      top = std::max(top, height(k, v));
    }
  }
  return std::max(0.0, top - part_low);
}

const safety::RobotModel& CellScene::robot() const { return impl_->robot; }
const CellLayout& CellScene::layout() const { return impl_->layout; }
bool CellScene::holding() const { return impl_->held >= 0; }
double CellScene::held_extent_m() const { return impl_->held < 0 ? 0.0 : impl_->held_extent; }

}  // namespace hybridcell::motion
