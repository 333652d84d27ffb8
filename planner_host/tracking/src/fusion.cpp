#include "hybridcell/tracking/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace hybridcell::tracking {
namespace {

constexpr double kUsToS = 1e-6;

double to_s(std::uint64_t us) { return static_cast<double>(us) * kUsToS; }
std::uint64_t to_us(double s) { return static_cast<std::uint64_t>(std::llround(s * 1e6)); }

// Where an uninitialised joint borrows its position from: its parent in the tree.
constexpr std::array<hw::Joint, hw::kJointCount> kFallback = [] {
  std::array<hw::Joint, hw::kJointCount> f{};
  f[0] = hw::Joint::kSpine;
  for (const hw::Bone& b : hw::kBones) f[hw::index(b.child)] = b.parent;
  return f;
}();
// Tree order first (a parent is settled before its children), then the trunk's cross links.
constexpr std::array<hw::Bone, kLinkCount> kLinks = [] {
  using hw::Joint;
  std::array<hw::Bone, kLinkCount> l{};
  for (std::size_t b = 0; b < hw::kBoneCount; ++b) l[b] = hw::kBones[b];
  l[hw::kBoneCount + 0] = {Joint::kHipLeft, Joint::kHipRight};
  l[hw::kBoneCount + 1] = {Joint::kShoulderLeft, Joint::kShoulderRight};
  l[hw::kBoneCount + 2] = {Joint::kSpine, Joint::kHipLeft};
  l[hw::kBoneCount + 3] = {Joint::kSpine, Joint::kHipRight};
  l[hw::kBoneCount + 4] = {Joint::kSpine, Joint::kShoulderLeft};
  l[hw::kBoneCount + 5] = {Joint::kSpine, Joint::kShoulderRight};
  return l;
}();
constexpr double kUninitialisedSigma = 0.5;  // m: a joint never seen is somewhere near its parent

}  // namespace

struct HumanTracker::Measured {
  std::uint32_t body_id = 0;
  int used = 0;
  std::array<Eigen::Vector3d, hw::kJointCount> p{};
  std::array<hw::JointState, hw::kJointCount> state{};
  std::array<double, hw::kJointCount> range_m{};
};

const char* to_string(FrameStatus s) {
  switch (s) {
    case FrameStatus::kOk: return "ok";
    case FrameStatus::kUnknownSensor: return "sensor not in calibration";
    case FrameStatus::kInvalidFrame: return "invalid frame";
    case FrameStatus::kTooOld: return "frame too old";
    case FrameStatus::kFromFuture: return "frame from the future";
    case FrameStatus::kFrozen: return "sensor frozen (repeats its bodies)";
    case FrameStatus::kExcluded:
      return "sensor excluded (knocked since calibration)";
  }
  return "invalid";
}

HumanTracker::HumanTracker(Calibration calibration, FusionConfig config)
    : calibration_(std::move(calibration)), config_(config), uncertainty_(config.uncertainty) {
  if (calibration_.sensors.size() > kMaxSensors) {
    throw CalibrationError("calibration lists " + std::to_string(calibration_.sensors.size()) +
                           " sensors, the tracker supports " + std::to_string(kMaxSensors));
  }
  for (std::size_t i = 0; i < calibration_.sensors.size(); ++i) {
    sensor_stats_[i].sensor_id = calibration_.sensors[i].sensor_id;
    calibration_error_m_ = std::max(calibration_error_m_, calibration_.sensors[i].error_m);
  }
  using hw::Joint;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    JointFilterConfig joint_filter = config_.filter;
    const auto joint = static_cast<Joint>(j);
    if (joint == Joint::kElbowLeft || joint == Joint::kElbowRight || joint == Joint::kKneeLeft ||
        joint == Joint::kKneeRight) {
      joint_filter.accel_psd *= config_.limb_accel_scale;
    } else if (joint == Joint::kWristLeft || joint == Joint::kWristRight ||
               joint == Joint::kHandLeft || joint == Joint::kHandRight ||
               joint == Joint::kAnkleLeft || joint == Joint::kAnkleRight ||
               joint == Joint::kFootLeft || joint == Joint::kFootRight) {
      joint_filter.accel_psd *= config_.distal_accel_scale;
    }
    JointImmConfig& imm = filter_[j];
    imm.steady = joint_filter;
    imm.steady.accel_psd *= config_.steady_accel_scale;
    imm.manoeuvre = joint_filter;
    imm.manoeuvre.accel_psd *= config_.manoeuvre_accel_scale;
    imm.switch_probability = config_.imm_switch_probability;
  }
}

const SensorStats* HumanTracker::sensor_stats(std::uint16_t sensor_id) const {
  for (std::size_t i = 0; i < calibration_.sensors.size(); ++i) {
    if (sensor_stats_[i].sensor_id == sensor_id) return &sensor_stats_[i];
  }
  return nullptr;
}

double HumanTracker::sigma_for(hw::JointState state, double range_m) const {
  const double base =
      state == hw::JointState::kTracked ? config_.noise.tracked_m : config_.noise.inferred_m;
  return base + config_.noise.per_m2 * range_m * range_m;
}

double HumanTracker::median_distance(const Track& track, const Measured& body, double t_s) const {
  std::array<double, hw::kJointCount> d{};
  std::size_t n = 0;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    if (body.state[j] == hw::JointState::kNotTracked || !track.joints[j].initialised()) continue;
    d[n++] = (body.p[j] - track.joints[j].position_at(t_s, filter_[j])).norm();
  }
  if (n < 3) return 1e9;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(n / 2),
                   d.begin() + static_cast<std::ptrdiff_t>(n));
  return d[n / 2];
}

FrameStatus HumanTracker::admit(const hw::SkeletonFrame& frame, double t_s, double now_s,
                                std::size_t* slot) const {
  *slot = kMaxSensors;
  for (std::size_t i = 0; i < calibration_.sensors.size(); ++i) {
    if (calibration_.sensors[i].sensor_id == frame.sensor_id) *slot = i;
  }
  if (*slot == kMaxSensors) return FrameStatus::kUnknownSensor;
  if (hw::check_frame(frame) != hw::FrameCheck::kOk) return FrameStatus::kInvalidFrame;
  if (t_s > now_s + config_.max_frame_future_s) return FrameStatus::kFromFuture;
  if (t_s < now_s - config_.max_frame_age_s) return FrameStatus::kTooOld;
  return FrameStatus::kOk;
}

std::size_t HumanTracker::measure(const hw::SkeletonFrame& frame, std::size_t slot,
                                  std::array<Measured, hw::kMaxBodiesPerFrame>* bodies) const {
  const Eigen::Isometry3d& pose = calibration_.sensors[slot].cell_from_sensor;
  std::size_t body_count = 0;
  for (std::size_t b = 0; b < frame.body_count; ++b) {
    Measured& m = (*bodies)[body_count];
    m.body_id = frame.bodies[b].body_id;
    m.used = 0;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      const hw::JointSample& s = frame.bodies[b].joints[j];
      m.state[j] = s.state;
      if (s.state == hw::JointState::kNotTracked) continue;
      const Eigen::Vector3d local(s.position_m[0], s.position_m[1], s.position_m[2]);
      m.range_m[j] = local.norm();
      m.p[j] = pose * local;
      ++m.used;
    }
    if (m.used >= config_.min_joints) ++body_count;
  }
  return body_count;
}

void HumanTracker::associate(const std::array<Measured, hw::kMaxBodiesPerFrame>& bodies,
                             std::size_t body_count, double t, std::size_t slot) {
  // Greedy assignment on (body, track) costs, cheapest first; at most 6 x 8 pairs.
  struct Pair {
    double cost;
    double raw;
    std::size_t body;
    std::size_t track;
  };
  std::array<Pair, hw::kMaxBodiesPerFrame * kMaxTracks> pairs{};
  std::size_t pair_count = 0;
  std::array<double, hw::kMaxBodiesPerFrame> nearest{};
  nearest.fill(1e9);
  for (std::size_t b = 0; b < body_count; ++b) {
    for (std::size_t k = 0; k < kMaxTracks; ++k) {
      const Track& tr = tracks_[k];
      if (!tr.used) continue;
      const double raw = median_distance(tr, bodies[b], t);
      nearest[b] = std::min(nearest[b], raw);
      if (raw > config_.associate_max_m) continue;
      // Sticky identity: the sensor's own id for this body is strong evidence.
      const bool same = tr.has_body_of_sensor[slot] && tr.body_of_sensor[slot] == bodies[b].body_id;
      pairs[pair_count++] = {same ? raw * 0.5 : raw, raw, b, k};
    }
  }
  std::sort(pairs.begin(), pairs.begin() + static_cast<std::ptrdiff_t>(pair_count),
            [](const Pair& a, const Pair& c) { return a.cost < c.cost; });
  std::array<bool, hw::kMaxBodiesPerFrame> body_done{};
  std::array<bool, kMaxTracks> track_done{};
  for (std::size_t i = 0; i < pair_count; ++i) {
    const Pair& p = pairs[i];
    if (body_done[p.body] || track_done[p.track]) continue;
    body_done[p.body] = true;
    track_done[p.track] = true;
    Track& tr = tracks_[p.track];
    const double since = std::max(0.0, t - tr.last_accepted_s);
    if (p.raw > config_.jump_tolerance_m + config_.max_body_speed_mps * since) {
      tr.last_jump_s = std::max(tr.last_jump_s, t);
      ++sensor_stats_[slot].jumps;
      continue;
    }
    apply(tr, bodies[p.body], t, slot);
  }
  for (std::size_t b = 0; b < body_count; ++b) {
    if (!body_done[b] && nearest[b] > config_.spawn_exclusion_m) spawn(bodies[b], t, slot);
  }
}

FrameStatus HumanTracker::add_frame(const hw::SkeletonFrame& frame, std::uint64_t now_us) {
  const double t = to_s(frame.capture_time_us);
  const double now = to_s(now_us);
  std::size_t slot = kMaxSensors;
  const FrameStatus status = admit(frame, t, now, &slot);
  if (status != FrameStatus::kOk) {
    ++refused_;
    if (slot != kMaxSensors) ++sensor_stats_[slot].refused;
    return status;
  }
  const bool is_frozen = frozen(frame, slot);
  std::array<Measured, hw::kMaxBodiesPerFrame> bodies{};
  const std::size_t body_count = measure(frame, slot, &bodies);
  if (is_frozen) {
    // Nothing of a stuck sensor reaches the filters; the people it claims to see are suspect.
    mark_frozen(bodies, body_count, t, slot);
    ++refused_;
    ++sensor_stats_[slot].refused;
    ++sensor_stats_[slot].frozen;
    return FrameStatus::kFrozen;
  }
  ++sensor_stats_[slot].frames;
  newest_capture_s_ = std::max(newest_capture_s_, t);
  expire(now);
  associate(bodies, body_count, t, slot);
  uncertainty_.end_frame(slot, t);
  return FrameStatus::kOk;
}

bool HumanTracker::frozen(const hw::SkeletonFrame& frame, std::size_t slot) {
  Repeats& r = repeats_[slot];
  const auto same_body = [&](const hw::Body& a, const hw::Body& b) {
    if (a.body_id != b.body_id) return false;
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      if (a.joints[j].state != b.joints[j].state) return false;
      if (a.joints[j].state == hw::JointState::kNotTracked) continue;
      for (std::size_t k = 0; k < 3; ++k) {
        if (std::abs(a.joints[j].position_m[k] - b.joints[j].position_m[k]) > config_.frozen_tolerance_m) {
          return false;
        }
      }
    }
    return true;
  };
  bool repeated = frame.body_count > 0 && frame.body_count == r.body_count;
  for (std::size_t b = 0; repeated && b < frame.body_count; ++b) {
    bool found = false;
    for (std::size_t m = 0; !found && m < r.body_count; ++m) found = same_body(frame.bodies[b], r.bodies[m]);
    repeated = found;
  }
  if (repeated) {
    // Compared with the first frame of the run, so a slow creep within the tolerance still ends it.
    r.count = std::min(r.count + 1, config_.frozen_after_frames);
  } else {
    r.count = 0;
    r.body_count = frame.body_count;
    std::copy_n(frame.bodies.begin(), frame.body_count, r.bodies.begin());
  }
  sensor_stats_[slot].frozen_now = r.count >= config_.frozen_after_frames;
  return sensor_stats_[slot].frozen_now;
}

void HumanTracker::mark_frozen(const std::array<Measured, hw::kMaxBodiesPerFrame>& bodies,
                               std::size_t body_count, double t_s, std::size_t slot) {
  for (Track& tr : tracks_) {
    if (!tr.used) continue;
    bool claimed = false;
    for (std::size_t b = 0; b < body_count && !claimed; ++b) {
      claimed = (tr.has_body_of_sensor[slot] && tr.body_of_sensor[slot] == bodies[b].body_id) ||
                median_distance(tr, bodies[b], t_s) <= config_.associate_max_m;
    }
    if (claimed) tr.last_frozen_s = std::max(tr.last_frozen_s, t_s);
  }
}

void HumanTracker::apply(Track& tr, const Measured& body, double t_s, std::size_t slot) {
  SensorStats& stats = sensor_stats_[slot];
  int accepted = 0;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    if (body.state[j] == hw::JointState::kNotTracked) continue;
    JointImm& f = tr.joints[j];
    const double sigma = sigma_for(body.state[j], body.range_m[j]);
    const JointImmConfig& fc = filter_[j];
    const bool tracked = body.state[j] == hw::JointState::kTracked;
    bool ok = false;
    if (!f.initialised()) {
      f.initialise(body.p[j], sigma, t_s, fc);
      ok = true;
    } else {
      f.predict(t_s, fc);
      // The fused estimate before this measurement, the residual's other end; only where
      // another sensor updated the joint last, and gated out or not: the gate refusing a
      // displaced sensor's joints is part of the evidence (residual_uncertainty.hpp).
      const bool residual = tracked && tr.last_slot[j] != slot;
      const Eigen::Vector3d prior = residual ? f.position_at(t_s, fc) : Eigen::Vector3d::Zero();
      ok = f.update(body.p[j], t_s, sigma, config_.gate_chi2, config_.gate_floor_m, fc) ==
           GateResult::kAccepted;
      if (residual) uncertainty_.add(slot, body.p[j] - prior);
      // Gated out for this long, the filter's memory is worth less than a fresh measurement
      // (a punch outran the motion model). Only a body that passed the jump check gets here.
      if (!ok && tracked && t_s - f.last_measured() > config_.reinit_after_s) {
        f.initialise(body.p[j], sigma, t_s, fc);
        ok = true;
      }
    }
    if (ok) {
      tr.last_slot[j] = static_cast<std::uint8_t>(slot);
      ++accepted;
      ++stats.joints_accepted;
      if (tracked) tr.last_tracked_s[j] = std::max(tr.last_tracked_s[j], t_s);
    } else {
      ++stats.joints_rejected;
    }
  }
  // Every joint's estimate at the measurement time, once: the offsets from the root and the bone
  // lengths below both read them.
  std::array<Eigen::Vector3d, hw::kJointCount> at{};
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    if (tr.joints[j].initialised()) at[j] = tr.joints[j].position_at(t_s, filter_[j]);
  }
  const std::size_t root = hw::index(hw::Joint::kHipCenter);
  if (tr.joints[root].initialised()) {
    for (std::size_t j = 0; j < hw::kJointCount; ++j) {
      if (tr.joints[j].initialised() && tr.joints[j].last_measured() >= t_s) {
        tr.offset_from_root[j] = at[j] - at[root];
      }
    }
  }
  if (accepted == 0) return;
  learn_bones(tr, body, at);
  tr.last_accepted_s = std::max(tr.last_accepted_s, t_s);
  tr.body_of_sensor[slot] = body.body_id;
  tr.has_body_of_sensor[slot] = true;
  if (!tr.confirmed && ++tr.hits >= config_.confirm_hits) tr.confirmed = true;
}

void HumanTracker::learn_bones(Track& tr, const Measured& body,
                               const std::array<Eigen::Vector3d, hw::kJointCount>& at) const {
  for (std::size_t b = 0; b < kLinkCount; ++b) {
    const std::size_t pj = hw::index(kLinks[b].parent);
    const std::size_t cj = hw::index(kLinks[b].child);
    if (body.state[pj] != hw::JointState::kTracked || body.state[cj] != hw::JointState::kTracked) {
      continue;
    }
    if (!tr.joints[pj].initialised() || !tr.joints[cj].initialised()) continue;
    // Filtered ends, not raw measurements: the raw length is biased up by the sensor noise.
    const double len = (at[cj] - at[pj]).norm();
    const int n = std::min(tr.bone_samples[b] + 1, config_.bone_learn_samples);
    tr.bone_m[b] += (len - tr.bone_m[b]) / n;
    tr.bone_samples[b] = n;
  }
}

void HumanTracker::constrain_bones(const Track& tr, TrackView* out) const {
  if (!(config_.bone_constraint > 0)) return;
  // Gauss-Seidel over the links (bones in tree order, then the trunk's cross links): each link's
  // length error is shared between its ends by their variances (the surer end moves less); a
  // few sweeps settle the chain.
  for (int sweep = 0; sweep < config_.bone_iterations; ++sweep) {
    for (std::size_t b = 0; b < kLinkCount; ++b) {
      if (tr.bone_samples[b] < config_.bone_min_samples) continue;
      const std::size_t pj = hw::index(kLinks[b].parent);
      const std::size_t cj = hw::index(kLinks[b].child);
      const Eigen::Vector3d d = out->position[cj] - out->position[pj];
      const double len = d.norm();
      if (len < 1e-6) continue;
      const double vp = out->sigma_m[pj] * out->sigma_m[pj];
      const double vc = out->sigma_m[cj] * out->sigma_m[cj];
      const Eigen::Vector3d step = config_.bone_constraint * (tr.bone_m[b] - len) * (d / len);
      out->position[cj] += (vc / (vp + vc)) * step;
      out->position[pj] -= (vp / (vp + vc)) * step;
    }
  }
}

void HumanTracker::spawn(const Measured& body, double t_s, std::size_t slot) {
  for (Track& tr : tracks_) {
    if (tr.used) continue;
    tr = Track{};
    tr.used = true;
    tr.id = next_id_;
    next_id_ = static_cast<std::uint16_t>(next_id_ == 0xFFFF ? 1 : next_id_ + 1);
    tr.born_s = t_s;
    tr.last_accepted_s = t_s;
    apply(tr, body, t_s, slot);
    return;
  }
  // Pool full: more bodies than the tracker can follow. Counted; the snapshot stays honest
  // about the tracks it has.
  ++sensor_stats_[slot].refused;
}

void HumanTracker::expire(double now_s) {
  for (Track& tr : tracks_) {
    if (!tr.used) continue;
    const bool stale_tentative = !tr.confirmed && now_s - tr.born_s > config_.confirm_window_s;
    const bool forgotten = now_s - tr.last_accepted_s > config_.forget_after_s;
    if (stale_tentative || forgotten) tr.used = false;
  }
}

void HumanTracker::view(const Track& tr, double state_s, double now_s, TrackView* out) const {
  out->id = tr.id;
  out->last_update_us = to_us(tr.last_accepted_s);
  bool all_visible = true;
  for (std::size_t j = 0; j < hw::kJointCount; ++j) {
    std::size_t src = j;
    // Walk up the tree to a joint that has been seen (HipCenter falls back to Spine).
    for (int hop = 0; hop < 4 && !tr.joints[src].initialised(); ++hop) {
      src = hw::index(kFallback[src]);
    }
    const JointImm& f = tr.joints[src];
    double sigma = kUninitialisedSigma;
    out->position[j] = Eigen::Vector3d::Zero();
    if (f.initialised()) f.estimate_at(state_s, filter_[src], &out->position[j], &sigma);
    const JointImm& root = tr.joints[hw::index(hw::Joint::kHipCenter)];
    if (src == j && j != hw::index(hw::Joint::kHipCenter) && root.initialised() &&
        state_s - f.last_measured() > config_.anchor_after_s &&
        state_s - root.last_measured() < config_.anchor_after_s) {
      out->position[j] =
          root.position_at(state_s, filter_[hw::index(hw::Joint::kHipCenter)]) + tr.offset_from_root[j];
    }
    out->sigma_m[j] = src == j ? sigma : std::max(kUninitialisedSigma, sigma);
    out->visible[j] = src == j && now_s - tr.last_tracked_s[j] <= config_.joint_visible_s;
    all_visible = all_visible && out->visible[j];
  }
  constrain_bones(tr, out);
  const double silent = now_s - tr.last_accepted_s;
  if (silent > config_.lost_after_s) {
    out->state = protocol::TrackingState::kLost;
  } else if (tr.last_jump_s > tr.last_accepted_s && silent > config_.implausible_after_s) {
    out->state = protocol::TrackingState::kImplausible;
  } else if (tr.last_frozen_s >= 0 && now_s - tr.last_frozen_s <= config_.frozen_hold_s) {
    out->state = protocol::TrackingState::kImplausible;
  } else {
    out->state = all_visible ? protocol::TrackingState::kTracked : protocol::TrackingState::kOccluded;
  }
}

void HumanTracker::snapshot(std::uint64_t now_us, FusedHumans* out) const {
  const double now = to_s(now_us);
  out->state_time_us = to_us(newest_capture_s_);
  out->capture_time_us = out->state_time_us;
  out->count = 0;
  out->uncertainty_m = std::max(uncertainty_.estimate_m(), calibration_error_m_);
  for (const Track& tr : tracks_) {
    if (!tr.used || !tr.confirmed || now - tr.last_accepted_s > config_.forget_after_s) continue;
    TrackView& v = out->tracks[out->count++];
    view(tr, newest_capture_s_, now, &v);
    if (v.state != protocol::TrackingState::kLost) {
      out->capture_time_us = std::min(out->capture_time_us, v.last_update_us);
    }
  }
}

}  // namespace hybridcell::tracking
