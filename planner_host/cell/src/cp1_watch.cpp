#include <cstdio>
#include <algorithm>
#include <cmath>

#include "hybridcell/cell/control_point_watch.hpp"

namespace hybridcell::cell {

const char* to_string(ScanVerdict v) {
  switch (v) {
    case ScanVerdict::kHumanNear: return "human_near";
    case ScanVerdict::kForeign: return "foreign_cluster";
    case ScanVerdict::kSettling: return "settling";
    case ScanVerdict::kUnchanged: return "unchanged";
    case ScanVerdict::kDecided: return "decided";
    case ScanVerdict::kNoReference: return "no_reference";
    case ScanVerdict::kUnrecognised: return "unrecognised";
  }
  return "settling";
}

Cp1Watch::Cp1Watch(ControlPointDecisionConfig config, parts::Region bin, std::vector<parts::PartModel> models,
                   parts::IdentifyConfig id_config)
    : config_(config), bin_(bin), models_(std::move(models)), id_config_(std::move(id_config)) {}

void Cp1Watch::start_pick() {
  mode_ = Mode::kPick;
  reference_.clear();
  last_.clear();
  run_ = 0;
  pending_gone_ = -1;
}

void Cp1Watch::start_return() {
  mode_ = Mode::kReturn;
  last_.clear();
  run_ = 0;
}

bool Cp1Watch::same_cluster(const parts::Points& a, const parts::Points& b) const {
  const double na = static_cast<double>(a.size()), nb = static_cast<double>(b.size());
  return (parts::centroid(a) - parts::centroid(b)).norm() <= config_.same_cluster_m &&
         std::abs(na - nb) <= config_.point_count_ratio * std::max(na, nb);
}

Cp1Watch::Match Cp1Watch::match(const std::vector<parts::Points>& ref, const std::vector<parts::Points>& now) const {
  // Each current cluster takes the nearest unused reference cluster that is the same part; one
  // without any is something the reference does not explain.
  Match m;
  m.clean = true;
  std::vector<bool> used(ref.size(), false);
  for (const parts::Points& c : now) {
    const Eigen::Vector3d at = parts::centroid(c);
    std::size_t best = ref.size();
    double best_d = 1e9;
    for (std::size_t i = 0; i < ref.size(); ++i) {
      const double d = (parts::centroid(ref[i]) - at).norm();
      if (!used[i] && d < best_d && same_cluster(ref[i], c)) {
        best = i;
        best_d = d;
      }
    }
    if (best == ref.size()) {
      m.clean = false;
    } else {
      used[best] = true;
    }
  }
  for (std::size_t i = 0; i < ref.size(); ++i) {
    if (!used[i]) m.gone.push_back(i);
  }
  return m;
}

bool Cp1Watch::same_scene(const std::vector<parts::Points>& a, const std::vector<parts::Points>& b) const {
  if (a.size() != b.size()) return false;
  const Match m = match(a, b);
  return m.clean && m.gone.empty();
}

std::optional<Cp1Watch::Event> Cp1Watch::scan(const std::vector<parts::Points>& all, const Eigen::Vector3d& origin,
                                              bool human_clear) {
  std::vector<parts::Points> now;
  for (const parts::Points& c : all) {
    if (!c.empty() && bin_.contains(parts::centroid(c))) now.push_back(c);
  }
  if (!human_clear) {
    verdict_ = ScanVerdict::kHumanNear;
    run_ = 0;
    last_.clear();
    return std::nullopt;
  }
  // A run of agreeing scans: this one must show the same scene as the previous clean one.
  const bool continues = run_ > 0 && same_scene(last_, now);
  last_ = now;
  if (mode_ == Mode::kIdle || mode_ == Mode::kDone) {
    verdict_ = ScanVerdict::kUnchanged;
    return std::nullopt;
  }
  if (mode_ == Mode::kPick && static_cast<int>(reference_.size()) < config_.agree_scans) {
    if (reference_.empty() || !same_scene(reference_.back(), now)) reference_.clear();
    reference_.push_back(now);
    ref_origin_ = origin;
    run_ = 0;
    verdict_ = ScanVerdict::kNoReference;
    return std::nullopt;
  }
  if (mode_ == Mode::kReturn) {
    const bool restored = before_wrong_.empty() || same_scene(before_wrong_, now);
    run_ = restored ? (continues ? run_ + 1 : 1) : 0;
    if (run_ < config_.agree_scans) {
      verdict_ = restored ? ScanVerdict::kSettling : ScanVerdict::kUnchanged;
      return std::nullopt;
    }
    mode_ = Mode::kDone;
    verdict_ = ScanVerdict::kDecided;
    return Event{Event::Kind::kRestored, "", "control point 1: the bin is as before the wrong pick (" +
                                                 std::to_string(now.size()) + " parts, " +
                                                 std::to_string(config_.agree_scans) + " scans agree)"};
  }
  const std::vector<parts::Points>& ref = reference_.back();
  const Match m = match(ref, now);
  if (!m.clean || m.gone.size() > 1) {
    // An arm or a body merged with the parts, a part moved, or several gone at once (occlusion).
    verdict_ = ScanVerdict::kForeign;
    run_ = 0;
    return std::nullopt;
  }
  if (m.gone.empty()) {
    verdict_ = ScanVerdict::kUnchanged;
    run_ = 0;
    return std::nullopt;
  }
  const int gone = static_cast<int>(m.gone.front());
  run_ = continues && gone == pending_gone_ ? run_ + 1 : 1;
  pending_gone_ = gone;
  if (run_ < config_.agree_scans) {
    verdict_ = ScanVerdict::kSettling;
    return std::nullopt;
  }
  // Identify the vanished cluster in each reference scan until one is recognised: a frame's
  // noise can push a true part past the threshold; no frame recognising it means "unknown".
  const parts::Points& vanished = ref[static_cast<std::size_t>(gone)];
  parts::Identification id;
  for (const auto& r : reference_) {
    for (const parts::Points& c : r) {
      if (!same_cluster(c, vanished)) continue;
      id = parts::identify_cluster(c, ref_origin_, models_, id_config_);
      break;
    }
    if (id.known) break;
  }
  before_wrong_ = ref;
  mode_ = Mode::kDone;
  verdict_ = ScanVerdict::kDecided;
  const Eigen::Vector3d at = parts::centroid(vanished);
  char where[96];
  std::snprintf(where, sizeof where, " from %.3f,%.3f,%.3f", at.x(), at.y(), at.z());
  Event e{Event::Kind::kTaken, id.known ? id.part : "unknown",
          "control point 1: human took " + (id.known ? id.part : "an unrecognised part (" + id.reason + ")") + where +
              " (" + std::to_string(config_.agree_scans) + " clean scans agree)"};
  return e;
}

}  // namespace hybridcell::cell
