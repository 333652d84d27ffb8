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
    case ScanVerdict::kReferenceLearnt: return "reference_learnt";
    case ScanVerdict::kReferenceReplaced: return "reference_replaced";
  }
  return "settling";
}

Cp1Watch::Cp1Watch(ControlPointDecisionConfig config, parts::Region bin, std::vector<parts::PartModel> models,
                   parts::IdentifyConfig id_config)
    : config_(config), bin_(bin), models_(std::move(models)), id_config_(std::move(id_config)) {}

void Cp1Watch::start_pick() {
  mode_ = Mode::kPick;
  if (!has_reference()) reference_.clear();  // an unfinished one is rebuilt from this pick's scans
  carried_ = !reference_.empty();
  agreed_.clear();
  run_ = 0;
  pending_gone_.clear();
  unresolved_ = 0;
}

void Cp1Watch::start_return() {
  mode_ = Mode::kReturn;
  agreed_.clear();
  run_ = 0;
  unresolved_ = 0;
}

void Cp1Watch::idle() {
  mode_ = Mode::kIdle;
  agreed_.clear();
  run_ = 0;
  pending_gone_.clear();
  unresolved_ = 0;
}

Cp1Watch::Scene Cp1Watch::make_scene(std::vector<parts::Points> clusters) {
  parts::Points all;
  for (const parts::Points& c : clusters) all.insert(all.end(), c.begin(), c.end());
  Scene s{std::move(clusters), parts::KdTree(std::move(all))};
  return s;
}

double Cp1Watch::covered(const parts::Points& c, const parts::KdTree& tree) const {
  if (c.empty() || tree.empty()) return 0;
  const double r2 = config_.point_match_m * config_.point_match_m;
  std::size_t n = 0;
  for (const Eigen::Vector3d& p : c) n += tree.nearest(p).squared_distance <= r2 ? 1 : 0;
  return static_cast<double>(n) / static_cast<double>(c.size());
}

Cp1Watch::Match Cp1Watch::match(const Scene& ref, const Scene& now) const {
  // Point by point: a current cluster made mostly of points the reference lacks is something new
  // (an arm, a body joined with a part, a moved part); a reference cluster whose points are
  // mostly missing has gone. Clusters that merge or split between frames change neither.
  Match m;
  m.clean = true;
  for (const parts::Points& c : now.clusters) {
    if (covered(c, ref.tree) < config_.cover_fraction) m.clean = false;
  }
  for (std::size_t i = 0; i < ref.clusters.size(); ++i) {
    if (covered(ref.clusters[i], now.tree) < config_.cover_fraction) m.gone.push_back(i);
  }
  return m;
}

bool Cp1Watch::same_scene(const Scene& a, const Scene& b) const {
  const Match m = match(a, b);
  return m.clean && m.gone.empty();
}

std::optional<Cp1Watch::Event> Cp1Watch::scan(const std::vector<parts::Points>& all, const Eigen::Vector3d& origin,
                                              bool human_clear) {
  note_.clear();
  warning_.clear();
  if (!human_clear) {
    verdict_ = ScanVerdict::kHumanNear;
    run_ = 0;
    agreed_.clear();
    return std::nullopt;
  }
  std::vector<parts::Points> in_bin;
  for (const parts::Points& c : all) {
    if (!c.empty() && bin_.contains(parts::centroid(c))) in_bin.push_back(c);
  }
  Scene now = make_scene(std::move(in_bin));
  // A run of agreeing scans: this one must show the same scene as the previous clean one.
  const bool continues = !agreed_.empty() && same_scene(agreed_.back(), now);
  if (!continues) agreed_.clear();
  agreed_.push_back(std::move(now));
  if (static_cast<int>(agreed_.size()) > config_.agree_scans) agreed_.erase(agreed_.begin());
  const Scene& cur = agreed_.back();
  const bool agreed = static_cast<int>(agreed_.size()) >= config_.agree_scans;
  const std::string clusters_now = std::to_string(cur.clusters.size()) + " clusters";

  if (mode_ == Mode::kIdle || mode_ == Mode::kDone) {
    // No wait: agreeing clean scans keep the reference up to date for the next pick.
    if (!agreed) {
      verdict_ = has_reference() ? ScanVerdict::kSettling : ScanVerdict::kNoReference;
      return std::nullopt;
    }
    const bool had = has_reference();
    const bool same = had && same_scene(reference_.back(), cur);
    if (!same) {
      note_ = "control point 1: new reference of the bin while no pick is awaited (" + clusters_now +
              (had ? ", was " + std::to_string(reference_.back().clusters.size()) + " clusters" : "") + ", " +
              std::to_string(config_.agree_scans) + " clean scans agree)";
    }
    reference_ = agreed_;
    ref_origin_ = origin;
    verdict_ = same ? ScanVerdict::kUnchanged : ScanVerdict::kReferenceLearnt;
    return std::nullopt;
  }
  if (mode_ == Mode::kPick && !has_reference()) {
    if (agreed) {
      reference_ = agreed_;
      ref_origin_ = origin;
      carried_ = false;
    }
    run_ = 0;
    verdict_ = ScanVerdict::kNoReference;
    return std::nullopt;
  }
  if (mode_ == Mode::kReturn) {
    const bool restored = !before_wrong_ || same_scene(*before_wrong_, cur);
    run_ = restored ? (continues ? run_ + 1 : 1) : 0;
    const std::size_t parts_seen = cur.clusters.size();
    if (run_ < config_.agree_scans) {
      verdict_ = restored ? ScanVerdict::kSettling : ScanVerdict::kUnchanged;
      return std::nullopt;
    }
    reference_ = agreed_;  // the restored bin is the next pick's reference
    ref_origin_ = origin;
    mode_ = Mode::kDone;
    verdict_ = ScanVerdict::kDecided;
    return Event{Event::Kind::kRestored, "", "control point 1: the bin is as before the wrong pick (" +
                                                 std::to_string(parts_seen) + " clusters, " +
                                                 std::to_string(config_.agree_scans) + " scans agree)"};
  }
  const Scene& ref = reference_.back();
  const Match m = match(ref, cur);
  if (!m.clean && m.gone.empty() && carried_) {
    // Something was added to the bin since the carried reference (a part put back): once
    // agree_scans clean scans agree on it, they are the bin.
    run_ = 0;
    if (!agreed) {
      verdict_ = ScanVerdict::kForeign;
      return std::nullopt;
    }
    note_ = "control point 1: the carried reference (" + std::to_string(ref.clusters.size()) +
            " clusters) does not explain the bin (" + clusters_now + ", nothing gone, " +
            std::to_string(config_.agree_scans) + " clean scans agree): replaced";
    reference_ = agreed_;
    ref_origin_ = origin;
    carried_ = false;
    verdict_ = ScanVerdict::kReferenceReplaced;
    return std::nullopt;
  }
  if (!m.clean) {
    // An arm or a body joined with the parts, or a part moved.
    verdict_ = ScanVerdict::kForeign;
    run_ = 0;
    return std::nullopt;
  }
  if (m.gone.empty()) {
    verdict_ = ScanVerdict::kUnchanged;
    run_ = 0;
    unresolved_ = 0;
    return std::nullopt;
  }
  if (m.gone != pending_gone_) unresolved_ = 0;
  run_ = continues && m.gone == pending_gone_ ? run_ + 1 : 1;
  pending_gone_ = m.gone;
  if (run_ < config_.agree_scans) {
    verdict_ = ScanVerdict::kSettling;
    return std::nullopt;
  }
  // Identify the vanished clusters as one, then their counterparts in each other reference scan,
  // until one is recognised: a frame's noise can push a true part past the threshold; no frame
  // recognising it means "unknown".
  parts::Points vanished;
  for (const std::size_t i : m.gone) vanished.insert(vanished.end(), ref.clusters[i].begin(), ref.clusters[i].end());
  const parts::KdTree vanished_tree(vanished);
  parts::Identification id = parts::identify_cluster(vanished, ref_origin_, models_, id_config_);
  for (std::size_t k = 0; k + 1 < reference_.size() && !id.known; ++k) {
    parts::Points counterpart;
    for (const parts::Points& c : reference_[k].clusters) {
      if (covered(c, vanished_tree) >= config_.cover_fraction) counterpart.insert(counterpart.end(), c.begin(), c.end());
    }
    if (!counterpart.empty()) id = parts::identify_cluster(counterpart, ref_origin_, models_, id_config_);
  }
  const Eigen::Vector3d at = parts::centroid(vanished);
  char where[96];
  std::snprintf(where, sizeof where, " from %.3f,%.3f,%.3f", at.x(), at.y(), at.z());
  std::string reason = id.reason;
  if (m.gone.size() > 1 && !id.known) {
    // Not one part: two taken at once, or parts hidden (occlusion) that may reappear. Wait, but
    // only for a bounded number of tries of the same gone set: then the worker is told.
    std::string sizes;
    for (const std::size_t i : m.gone) sizes += (sizes.empty() ? "" : "+") + std::to_string(ref.clusters[i].size());
    reason = std::to_string(m.gone.size()) + " clusters gone (" + sizes + " points) are not one known part: " +
             id.reason;
    ++unresolved_;
    run_ = 0;
    if (unresolved_ < kMaxUnresolvedTries) {
      warning_ = "control point 1: " + reason + where + ", try " + std::to_string(unresolved_) + " of " +
                 std::to_string(kMaxUnresolvedTries);
      verdict_ = ScanVerdict::kForeign;
      return std::nullopt;
    }
    reason += ", " + std::to_string(unresolved_) + " tries";
  }
  Event e{Event::Kind::kTaken, id.known ? id.part : "unknown",
          "control point 1: human took " + (id.known ? id.part : "an unrecognised part (" + reason + ")") + where +
              " (" + std::to_string(config_.agree_scans) + " clean scans agree)"};
  before_wrong_ = ref;
  reference_ = agreed_;  // the bin without that part: the next pick's reference
  ref_origin_ = origin;
  mode_ = Mode::kDone;
  verdict_ = ScanVerdict::kDecided;
  return e;
}

}  // namespace hybridcell::cell
