#include <algorithm>
#include <cstdio>
#include <cmath>

#include "hybridcell/cell/control_point_watch.hpp"

namespace hybridcell::cell {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

bool contains(const std::string& s, const char* what) { return s.find(what) != std::string::npos; }

}  // namespace

Cp2Watch::Cp2Watch(ControlPointDecisionConfig config, Eigen::Vector3d toward_robot)
    : config_(config), toward_(Eigen::Vector3d(toward_robot.x(), toward_robot.y(), 0).normalized()) {}

void Cp2Watch::start(const parts::PartModel& part, const parts::Similarity& required) {
  part_ = part;
  required_ = required;
  last_pose_.reset();
  run_ = 0;
  sent_.clear();
  verdict_ = ScanVerdict::kSettling;
}

Cp2Watch::Decision Cp2Watch::judge(const parts::Identification& id) const {
  Decision out;
  if (!part_) return out;
  parts::Cp2Config c2;
  c2.toward_robot = toward_;
  c2.orientation_tolerance_rad = config_.orientation_tolerance_deg * kRadPerDeg;
  // Every move of at least half a centimetre is worded; which of them are asked for is decided
  // below, per direction, against the tolerance.
  c2.position_tolerance_m = 0;
  const parts::Cp2Decision d = parts::check_placement(id, part_->name, required_, part_->symmetry, c2);
  out.measured = d.measured_pose;
  if (!id.known || id.ranking.empty()) {
    out.corrections = d.corrections;
    out.message = d.message;
    return out;
  }
  const Eigen::Vector3d c = part_->symmetry.center;
  const Eigen::Vector3d delta = required_.apply(c) - d.measured_pose.apply(c);
  const Eigen::Vector3d left = Eigen::Vector3d::UnitZ().cross(toward_);
  out.offset_toward_robot_m = delta.dot(toward_);
  out.offset_sideways_m = delta.dot(left);
  out.rotation_error_rad = d.rotation_error_rad;
  const double tol = config_.position_tolerance_m;
  const bool move_fwd = std::abs(out.offset_toward_robot_m) > tol, move_side = std::abs(out.offset_sideways_m) > tol;
  for (const std::string& line : d.corrections) {
    if (line.rfind("move ", 0) == 0) {
      const bool fwd_line = contains(line, "robot");
      if ((fwd_line && !move_fwd) || (!fwd_line && !move_side)) continue;
    }
    out.corrections.push_back(line);
  }
  out.pose_ok = d.rotation_error_rad <= c2.orientation_tolerance_rad && !move_fwd && !move_side;
  char nums[160];
  std::snprintf(nums, sizeof nums, " (offset %.1f cm toward the robot, %.1f cm to the left, rotation %.0f deg; tolerance %.1f cm, %.0f deg)",
                out.offset_toward_robot_m * 100, out.offset_sideways_m * 100, out.rotation_error_rad / kRadPerDeg, tol * 100,
                config_.orientation_tolerance_deg);
  if (out.pose_ok) {
    out.corrections.clear();
    out.message = std::string("pick and place") + nums;
  } else {
    out.message = "wait:";
    for (std::size_t i = 0; i < out.corrections.size(); ++i) out.message += (i ? ", " : " ") + out.corrections[i];
    out.message += nums;
  }
  return out;
}

std::optional<Cp2Watch::Decision> Cp2Watch::scan(const parts::Points& cluster, const Eigen::Vector3d& origin,
                                                 bool human_clear, const parts::IdentifyConfig& id_config) {
  if (!part_) {
    verdict_ = ScanVerdict::kUnchanged;
    return std::nullopt;
  }
  if (!human_clear) {
    verdict_ = ScanVerdict::kHumanNear;
    run_ = 0;
    last_pose_.reset();
    return std::nullopt;
  }
  const parts::Identification id = parts::identify_cluster(cluster, origin, {*part_}, id_config);
  if (!id.known || id.ranking.empty()) {
    verdict_ = ScanVerdict::kUnrecognised;
    reason_ = id.reason;
    run_ = 0;
    last_pose_.reset();
    return std::nullopt;
  }
  const parts::Similarity pose = id.ranking.front().pose;
  bool agrees = false;
  if (last_pose_) {
    const Eigen::Vector3d c = part_->symmetry.center;
    const Eigen::Vector3d d = pose.apply(c) - last_pose_->apply(c);
    agrees = std::hypot(d.x(), d.y()) <= config_.agree_position_m &&
             parts::rotation_error_rad(pose.rotation, last_pose_->rotation, part_->symmetry) <=
                 config_.agree_orientation_deg * kRadPerDeg;
  }
  run_ = agrees ? run_ + 1 : 1;
  last_pose_ = pose;
  if (run_ < config_.agree_scans) {
    verdict_ = ScanVerdict::kSettling;
    return std::nullopt;
  }
  Decision d = judge(id);
  const bool flip = std::find(d.corrections.begin(), d.corrections.end(), std::string(parts::kTurnUpsideDown)) != d.corrections.end();
  if (flip && run_ < 2 * config_.agree_scans) {
    verdict_ = ScanVerdict::kSettling;
    return std::nullopt;
  }
  std::string key = d.pose_ok ? "ok" : "wait";
  for (const std::string& c : d.corrections) key += "|" + c;
  if (key == sent_) {
    verdict_ = ScanVerdict::kUnchanged;
    return std::nullopt;
  }
  sent_ = key;
  verdict_ = ScanVerdict::kDecided;
  return d;
}

}  // namespace hybridcell::cell
