#include "hybridcell/world/parts_world.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

namespace hybridcell::world {
namespace {

constexpr double kBinGapM = 0.04;       // free space between parts in the bin
constexpr double kMinBinRowM = 1.1;     // the parts of a jet engine need rows this wide

Eigen::Matrix3d yaw(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Manifest poses (position, quaternion_wxyz) of every part, in the manifest's order.
std::vector<parts::Similarity> manifest_poses(const std::string& path, std::size_t count) {
  std::ifstream in(path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw WorldConfigError(path + ": not valid JSON: " + e.what());
  }
  const double unit = j.value("units", std::string("m")) == "mm" ? 0.001 : 1.0;
  std::vector<parts::Similarity> out;
  for (const auto& p : j.at("parts")) {
    parts::Similarity s;
    if (p.contains("position") && p["position"].is_array() && p["position"].size() == 3) {
      for (int i = 0; i < 3; ++i) s.translation[i] = unit * p["position"][static_cast<std::size_t>(i)].get<double>();
    }
    if (p.contains("quaternion_wxyz") && p["quaternion_wxyz"].is_array() && p["quaternion_wxyz"].size() == 4) {
      const auto& q = p["quaternion_wxyz"];
      Eigen::Quaterniond quat(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(), q[3].get<double>());
      if (quat.norm() > 1e-6) s.rotation = quat.normalized().toRotationMatrix();
    }
    out.push_back(s);
  }
  if (out.size() != count) throw WorldConfigError(path + ": parts list does not match the loaded part set");
  return out;
}

double xy_radius(const parts::TriangleMesh& mesh, const Eigen::Matrix3d& r) {
  parts::Points rotated;
  for (const auto& v : mesh.vertices) rotated.push_back(r * v);
  const parts::Box b = parts::bounding_box(rotated);
  double out = 0;
  for (const auto& p : rotated) out = std::max(out, (p - b.center()).head<2>().norm());
  return out;
}

}  // namespace

const char* to_string(Where where) {
  switch (where) {
    case Where::kBin: return "bin";
    case Where::kHand: return "hand";
    case Where::kCp2: return "cp2";
    case Where::kGripper: return "gripper";
    case Where::kFixture: return "fixture";
  }
  return "unknown";
}

parts::Similarity resting_pose(const parts::TriangleMesh& mesh, const Eigen::Matrix3d& rotation,
                               const Eigen::Vector2d& xy, double surface_z) {
  parts::Points rotated;
  rotated.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) rotated.push_back(rotation * v);
  const parts::Box box = parts::bounding_box(rotated);
  parts::Similarity p;
  p.rotation = rotation;
  p.translation = Eigen::Vector3d(xy.x() - box.center().x(), xy.y() - box.center().y(), surface_z - box.min.z());
  return p;
}

PartsWorld::PartsWorld(const WorldConfig& config, std::uint64_t seed, EventSink sink)
    : config_(config), set_(parts::load_manifest(config.manifest_path)), sink_(std::move(sink)) {
  if (!set_.ok()) throw WorldConfigError(set_.error);
  assembled_ = manifest_poses(config.manifest_path, set_.parts.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  // Stable sides: a tall part (a shaft) lies on its side, a flat one on either face.
  for (std::size_t i = 0; i < set_.parts.size(); ++i) {
    const parts::PartSpec& p = set_.parts[i];
    const parts::Box b = parts::bounding_box(p.mesh.vertices);
    const double height = b.size().z(), width = std::max(b.size().x(), b.size().y());
    Eigen::Matrix3d base = Eigen::Matrix3d::Identity();
    if (height > 1.5 * width) base = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
    else if (uni(rng) < 0.5) base = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Eigen::Matrix3d r = yaw(2 * M_PI * uni(rng)) * base;
    slots_.push_back({r, xy_radius(p.mesh, r)});
    PartState s;
    s.name = p.name;
    s.mesh = &p.mesh;
    parts_.push_back(s);
  }
  lay_out_bin();
}

void PartsWorld::lay_out_bin() {
  // Rows along x (across the bin sensor's image) in manifest order, centred on the CP1 region:
  // as wide as the region when the parts fit, wider (a square of their slots) when they do not.
  std::vector<std::size_t> in_bin;
  double area = 0, widest = 0;
  for (std::size_t i = 0; i < parts_.size(); ++i) {
    if (parts_[i].where != Where::kBin) continue;
    in_bin.push_back(i);
    const double d = 2 * slots_[i].radius + kBinGapM;
    area += d * d;
    widest = std::max(widest, d);
  }
  const Eigen::Vector3d& lo = config_.cp1.region_min_m;
  const Eigen::Vector3d& hi = config_.cp1.region_max_m;
  const double row_w = std::max({hi.x() - lo.x(), widest, 1.1 * std::sqrt(area)});
  std::vector<Eigen::Vector2d> centres;
  double x = 0, y = 0, row_depth = 0;
  for (const std::size_t i : in_bin) {
    const double d = 2 * slots_[i].radius + kBinGapM;
    if (x > 0 && x + d > row_w) {
      y += row_depth;
      x = 0;
      row_depth = 0;
    }
    centres.emplace_back(x + d / 2, y + d / 2);
    x += d;
    row_depth = std::max(row_depth, d);
  }
  const double depth = y + row_depth;
  const Eigen::Vector2d origin(0.5 * (lo.x() + hi.x()) - row_w / 2, 0.5 * (lo.y() + hi.y()) - depth / 2);
  for (std::size_t k = 0; k < in_bin.size(); ++k) {
    PartState& s = parts_[in_bin[k]];
    s.pose = resting_pose(*s.mesh, slots_[in_bin[k]].rotation, origin + centres[k], config_.cp1.surface_m.z());
    s.bin_pose = s.pose;
  }
}

PartState* PartsWorld::get(const std::string& name) {
  for (PartState& p : parts_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

void PartsWorld::emit(const std::string& kind, const PartState& p, const std::string& detail) const {
  if (sink_) sink_(kind, p, detail);
}

namespace {
bool fail(std::string* error, const std::string& what) {
  if (error != nullptr) *error = what;
  return false;
}
}  // namespace

parts::Similarity PartsWorld::fixture_pose(const PartState& p) const {
  const std::size_t i = static_cast<std::size_t>(&p - parts_.data());
  parts::Similarity fixture;
  fixture.rotation = yaw(config_.fixture_yaw_rad);
  fixture.translation = config_.fixture_m;
  return fixture.compose(assembled_[i]);
}

bool PartsWorld::preassemble(const std::string& name, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  p->where = Where::kFixture;
  p->pose = fixture_pose(*p);
  emit("preassembled", *p, "");
  lay_out_bin();  // the rest close up in the bin
  return true;
}

bool PartsWorld::take(const std::string& name, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  for (const PartState& q : parts_) {
    if (q.where == Where::kHand) return fail(error, "the hand already holds " + q.name);
  }
  if (p->where != Where::kBin && p->where != Where::kCp2) {
    return fail(error, name + " is on the " + to_string(p->where) + ", not in the bin or at cp2");
  }
  const std::string from = to_string(p->where);
  p->where = Where::kHand;
  emit("taken", *p, "from=" + from);
  return true;
}

bool PartsWorld::put_at_cp2(const std::string& name, const parts::Similarity& pose, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where != Where::kHand) return fail(error, name + " is not in the hand");
  p->where = Where::kCp2;
  p->pose = pose;
  emit("placed", *p, "at=cp2");
  return true;
}

bool PartsWorld::put_on_fixture(const std::string& name, const parts::Similarity* pose, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where != Where::kHand) return fail(error, name + " is not in the hand");
  p->where = Where::kFixture;
  p->pose = pose != nullptr ? *pose : fixture_pose(*p);
  emit("placed", *p, "at=fixture");
  return true;
}

bool PartsWorld::return_to_bin(const std::string& name, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where != Where::kHand) return fail(error, name + " is not in the hand");
  p->where = Where::kBin;
  p->pose = p->bin_pose;
  emit("returned", *p, "to=bin");
  return true;
}

bool PartsWorld::adjust_at_cp2(const std::string& name, const Eigen::Matrix3d& rotation, const Eigen::Vector3d& shift_m,
                               std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where != Where::kCp2) return fail(error, name + " is not at cp2");
  // Turned about the vertical through its footprint centre, then shifted; it stays on the table.
  const Eigen::Vector3d c = p->pose.apply(parts::bounding_box(p->mesh->vertices).center());
  parts::Similarity turned;
  turned.rotation = rotation;
  turned.translation = c - rotation * c + shift_m;
  p->pose = turned.compose(p->pose);
  // A turned-over part falls back onto the table.
  double lowest = 1e9;
  for (const auto& v : p->mesh->vertices) lowest = std::min(lowest, p->pose.apply(v).z());
  p->pose.translation.z() += config_.cp2.surface_m.z() - lowest;
  char detail[160];
  const Eigen::AngleAxisd aa(rotation);
  std::snprintf(detail, sizeof detail, "rotated_deg=%.1f shift_m=%.3f,%.3f,%.3f", aa.angle() * 180 / M_PI, shift_m.x(),
                shift_m.y(), shift_m.z());
  emit("corrected", *p, detail);
  return true;
}

bool PartsWorld::robot_take(const std::string& name, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where != Where::kCp2) return fail(error, name + " is not at cp2");
  p->where = Where::kGripper;
  emit("robot_took", *p, "from=cp2");
  return true;
}

bool PartsWorld::robot_assemble(const std::string& name, std::string* error) {
  std::lock_guard<std::mutex> lock(mutex_);
  PartState* p = get(name);
  if (p == nullptr) return fail(error, "no part named \"" + name + "\"");
  if (p->where == Where::kBin || p->where == Where::kHand || p->where == Where::kFixture) {
    return fail(error, name + " is in the " + std::string(to_string(p->where)) + ", not with the robot");
  }
  p->where = Where::kFixture;
  p->pose = fixture_pose(*p);
  emit("assembled", *p, "by=robot");
  return true;
}

std::vector<PartState> PartsWorld::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return parts_;
}

std::optional<PartState> PartsWorld::find(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const PartState& p : parts_) {
    if (p.name == name) return p;
  }
  return std::nullopt;
}

std::optional<std::string> PartsWorld::held() const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const PartState& p : parts_) {
    if (p.where == Where::kHand) return p.name;
  }
  return std::nullopt;
}

std::vector<std::string> PartsWorld::names() const {
  std::vector<std::string> out;
  for (const PartState& p : parts_) out.push_back(p.name);
  return out;
}

std::vector<std::string> PartsWorld::product_parts() const {
  std::vector<std::string> out;
  for (const parts::PartSpec& p : set_.parts) {
    if (p.in_product) out.push_back(p.name);
  }
  return out;
}

std::optional<parts::Similarity> PartsWorld::assembled_pose(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const PartState& p : parts_) {
    if (p.name == name) return fixture_pose(p);
  }
  return std::nullopt;
}

std::optional<parts::Similarity> PartsWorld::cp2_default_pose(const std::string& name) const {
  for (const PartState& p : parts_) {
    if (p.name == name) {
      return resting_pose(*p.mesh, Eigen::Matrix3d::Identity(), config_.cp2.surface_m.head<2>(), config_.cp2.surface_m.z());
    }
  }
  return std::nullopt;
}

Eigen::Vector3d PartsWorld::centre_of(const PartState& part) const {
  return part.pose.apply(parts::bounding_box(part.mesh->vertices).center());
}

}  // namespace hybridcell::world
