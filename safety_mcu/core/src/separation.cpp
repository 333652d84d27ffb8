#include "hybridcell/safety/separation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hybridcell/safety/geometry.hpp"

namespace hybridcell::safety {

void make_snapshot(const protocol::HumanSpheres& msg, HumanSnapshot* out) {
  out->capture_time_us = msg.capture_time_us;
  out->reported_uncertainty_m = 1e-3 * static_cast<double>(msg.tracking_uncertainty_mm);
  out->human_count = std::min<std::size_t>(msg.human_count, protocol::kMaxHumans);
  out->group_count = 0;
  for (std::size_t h = 0; h < out->human_count; ++h) {
    const protocol::Human& hm = msg.humans[h];
    const std::size_t n = std::min<std::size_t>(hm.sphere_count, protocol::kMaxSpheresPerHuman);
    out->state[h] = hm.state;
    out->id[h] = hm.id;
    out->sphere_count[h] = n;
    for (std::size_t i = 0; i < n; ++i) {
      const protocol::Sphere& s = hm.spheres[i];
      out->centre[h][i] = Eigen::Vector3d(s.x, s.y, s.z);
      out->radius[h][i] = s.radius;
    }
    for (std::size_t first = 0; first < n; first += kSphereGroup) {
      const std::size_t size = std::min(kSphereGroup, n - first);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t i = first; i < first + size; ++i) mean += out->centre[h][i];
      mean /= static_cast<double>(size);
      double bound = 0;
      for (std::size_t i = first; i < first + size; ++i) {
        bound = std::max(bound, (out->centre[h][i] - mean).norm() + out->radius[h][i]);
      }
      const std::size_t g = out->group_count++;
      out->group_human[g] = static_cast<std::uint8_t>(h);
      out->group_first[g] = static_cast<std::uint8_t>(first);
      out->group_size[g] = static_cast<std::uint8_t>(size);
      out->group_centre[g] = mean;
      out->group_radius[g] = bound;
    }
  }
}

double interval_pad_m(const RobotModel& m, const Rollout& r, std::size_t k, std::size_t link,
                      double extra_lever_m) {
  const RolloutInterval& iv = r.intervals[k];
  double pad = 0, s1 = 0, s2 = 0;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (m.lever_m[j][link] <= 0) continue;
    const double lever = m.lever_m[j][link] + extra_lever_m;
    pad += iv.pad_rad[j] * lever;
    const double dq = std::abs(r.postures[iv.to][j] - r.postures[iv.from][j]);
    s1 += dq;
    s2 += dq * lever;
  }
  // |d2P/dqi dqj| <= 2 x lever of the later joint, so a straight joint-space segment strays
  // from the chord of each link point by at most s1 * s2 / 4 (interpolation error bound /8).
  return pad + 0.25 * s1 * s2;
}

namespace {

// True when a sphere of radius `r` at squared distance `d2` from a bounding sphere of radius
// `reach` cannot come closer than `best`: sqrt(d2) - reach - r >= best, without the sqrt.
inline bool cannot_beat(double d2, double reach, double r, double best) {
  const double need = best + reach + r;
  return need > 0 && d2 >= need * need;
}

void finish_piece(SweptPiece* p) {
  p->mid = 0.25 * (p->a0 + p->b0 + p->a1 + p->b1);
  p->reach = std::sqrt(std::max({(p->a0 - p->mid).squaredNorm(), (p->b0 - p->mid).squaredNorm(),
                                 (p->a1 - p->mid).squaredNorm(), (p->b1 - p->mid).squaredNorm()})) +
             p->grow;
}

Eigen::Vector3d in_cell(const RobotPose& pose, std::size_t last_joint,
                        const std::array<float, 3>& v) {
  return pose.joint_rotation[last_joint] * Eigen::Vector3d(v[0], v[1], v[2]) + pose.tool_point;
}

// The pieces of interval k (links, then payload capsules) at ws->pieces[first..], posing the
// interval's postures first where no earlier interval did.
std::size_t build_interval(const RobotModel& model, const Rollout& rollout, const Payload& payload,
                           std::size_t k, std::size_t first, std::size_t* posed,
                           SeparationWorkspace* ws) {
  const std::size_t links = model.joint_count + 1;
  const std::size_t tool = model.joint_count;  // the tool link's capsule index
  const std::size_t last_joint = model.joint_count - 1;
  const RolloutInterval& iv = rollout.intervals[k];
  // Postures are used in increasing order (interval k spans k..k+1, or k alone).
  for (const std::size_t p : {static_cast<std::size_t>(iv.from), static_cast<std::size_t>(iv.to)}) {
    while (*posed <= p) {
      forward_kinematics(model, rollout.postures[*posed], &ws->poses[*posed]);
      ++*posed;
    }
  }
  const RobotPose& pa = ws->poses[iv.from];
  const RobotPose& pb = ws->poses[iv.to];
  std::size_t n = first;
  for (std::size_t l = 0; l < links; ++l) {
    SweptPiece& p = ws->pieces[n++];
    p.a0 = pa.capsules[l].a;
    p.b0 = pa.capsules[l].b;
    p.a1 = pb.capsules[l].a;
    p.b1 = pb.capsules[l].b;
    p.still = iv.from == iv.to;
    p.grow = pa.capsules[l].radius + interval_pad_m(model, rollout, k, l);
    finish_piece(&p);
  }
  // The held part moves with the flange: its points are at most their distance from the tool
  // point farther from every joint axis than the tool point is.
  for (std::size_t c = 0; c < payload.count; ++c) {
    const protocol::PayloadCapsule& pc = payload.capsules[c];
    const double reach = std::max(Eigen::Vector3d(pc.a[0], pc.a[1], pc.a[2]).norm(),
                                  Eigen::Vector3d(pc.b[0], pc.b[1], pc.b[2]).norm());
    SweptPiece& p = ws->pieces[n++];
    p.a0 = in_cell(pa, last_joint, pc.a);
    p.b0 = in_cell(pa, last_joint, pc.b);
    p.a1 = in_cell(pb, last_joint, pc.a);
    p.b1 = in_cell(pb, last_joint, pc.b);
    p.still = iv.from == iv.to;
    p.grow = static_cast<double>(pc.radius) + interval_pad_m(model, rollout, k, tool, reach);
    finish_piece(&p);
  }
  return n - first;
}

}  // namespace

double approach_distance_m(const SeparationConfig& c, double t_s) {
  const double near = c.human_speed_near_m_s * t_s + c.intrusion_m;
  if (near <= c.approach_transition_m) return std::max(near, c.min_approach_m);
  return std::max(c.human_speed_m_s * t_s + c.intrusion_m, c.approach_transition_m);
}

double effective_tracking_uncertainty_m(const SeparationConfig& config, double reported_m) {
  // NaN or a negative report cannot lower the floor: std::max keeps the first on NaN.
  return std::max(config.tracking_uncertainty_m, std::isfinite(reported_m) ? reported_m : 0.0);
}

void compute_separation(const RobotModel& model, const SeparationConfig& config,
                        const Rollout& rollout, const HumanSnapshot& humans, double data_age_s,
                        const Payload& payload_in, SeparationWorkspace* ws, SeparationResult* out,
                        SeparationPrefix* prefix) {
  Payload payload = payload_in;
  payload.count = std::min(payload.count, protocol::kMaxPayloadCapsules);
  out->required_m = approach_distance_m(config, std::max(data_age_s, 0.0) + rollout.horizon_s) +
                    effective_tracking_uncertainty_m(config, humans.reported_uncertainty_m) +
                    config.robot_uncertainty_m;
  const std::size_t links = model.joint_count + 1 + payload.count;
  const std::size_t intervals = std::min(rollout.interval_count, kMaxRolloutIntervals);
  const std::size_t stop_intervals =
      prefix != nullptr ? std::min(rollout.stop_interval_count, intervals) : intervals;
  double best = std::numeric_limits<double>::infinity();
  out->any_sphere = false;
  out->exact = true;
  out->human = out->sphere = out->interval = out->link = 0;
  for (std::size_t h = 0; h < humans.human_count; ++h) {
    if (humans.sphere_count[h] > 0) out->any_sphere = true;
  }
  SeparationResult stop_part;  // the stop roll-out's result, kept while a prefix goes on
  std::size_t posed = 0;
  if (prefix != nullptr) prefix->complete = 0;
  // Pieces are built interval by interval, so a search that ends early poses no more.
  for (std::size_t k = 0; k < intervals; ++k) {
    const std::size_t first = k * links;
    const std::size_t count = build_interval(model, rollout, payload, k, first, &posed, ws);
    ws->piece_count = first + count;
    for (std::size_t pi = first; pi < first + count; ++pi) {
      const SweptPiece& p = ws->pieces[pi];
      for (std::size_t g = 0; g < humans.group_count; ++g) {
        if (cannot_beat((humans.group_centre[g] - p.mid).squaredNorm(), p.reach,
                        humans.group_radius[g], best)) {
          continue;
        }
        const std::size_t h = humans.group_human[g];
        const std::size_t end = humans.group_first[g] + humans.group_size[g];
        for (std::size_t i = humans.group_first[g]; i < end; ++i) {
          const Eigen::Vector3d& c = humans.centre[h][i];
          const double r = humans.radius[h][i];
          if (cannot_beat((c - p.mid).squaredNorm(), p.reach, r, best)) continue;
          double core = point_segment_distance(c, p.a0, p.b0);
          if (!p.still) {
            // Every hull point is within max(|a1-a0|, |b1-b0|) of the start segment: a cheap
            // lower bound before the exact hull distance.
            const double shift =
                std::sqrt(std::max((p.a1 - p.a0).squaredNorm(), (p.b1 - p.b0).squaredNorm()));
            if (core - shift - p.grow - r >= best) continue;
            core = point_hull4_distance(c, p.a0, p.b0, p.a1, p.b1);
          }
          const double gap = core - p.grow - r;
          // A non-finite gap (corrupt geometry) must read as "touching", never as "far".
          if (!(gap >= best)) {
            best = std::isfinite(gap) ? gap : -std::numeric_limits<double>::infinity();
            out->human = h;
            out->sphere = i;
            out->interval = pi / links;
            out->link = pi % links;
            // The decision is made: a gap below the required separation is a STOP whatever the
            // rest of the swept volume holds, so the search ends here (SeparationResult). With
            // a prefix: below the floor no prefix through this interval passes.
            if (prefix == nullptr ? !(best >= out->required_m) : !(best >= prefix->floor_m)) {
              if (prefix == nullptr || k < stop_intervals) {
                out->exact = false;
                out->min_gap_m = best;
                return;
              }
              *out = stop_part;
              return;
            }
          }
        }
      }
    }
    if (prefix != nullptr) {
      prefix->min_through[k] = best;
      prefix->complete = k + 1;
      if (k + 1 == stop_intervals) {
        stop_part = *out;
        stop_part.min_gap_m = best;
      }
    }
  }
  if (prefix != nullptr && stop_intervals > 0 && prefix->complete >= stop_intervals) {
    *out = stop_part;
    return;
  }
  out->min_gap_m = best;
}

}  // namespace hybridcell::safety
