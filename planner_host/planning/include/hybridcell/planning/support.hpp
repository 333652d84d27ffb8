// Gravity and support (issue 23): a part may go in only where it rests stably on parts already
// in (the base stands on the table), unless the manifest declares it held ("held": "fixture" or
// "human"). Contacts are the face pairs of two parts that touch in the assembled pose: facing
// each other (antiparallel within ~2.6 degrees), within `contact_gap_m` of each other, the lower
// one facing upwards (its normal . up >= 0.2), and overlapping in the contact plane; each
// overlap polygon's corners are contact points.
// A part is stable on a set of supporters when
//   - gravity can be balanced: some contact normal lies within the friction angle of "up", or
//     the contact normals lean towards every side (a V-groove, a cone seat); and
//   - its centre of mass (uniform density) projects strictly inside the support polygon: the
//     convex hull of the contact points projected along gravity.
// Limits: line and point contacts (a cylinder lying in a trough of another radius) are not
// contacts here; a part held up only by them needs a declared hold. Friction is not modelled
// beyond the friction angle; nothing is simulated. Plain values; not thread-unsafe.
#pragma once

#include "hybridcell/planning/geometry.hpp"
#include "hybridcell/planning/manifest.hpp"

#include <vector>

namespace hybridcell::planning {

struct SupportConfig {
  double contact_gap_m{0.001};      // faces closer than this touch (the planner: 2x tolerance)
  double friction_angle_rad{0.35};  // ~20 degrees: a face tilted more than this alone slides
  double com_margin_m{1e-6};        // the centre of mass must be this far inside the polygon
};

struct SupportContact {
  int supporter{-1};       // manifest index of the part below
  Eigen::Vector3d point;   // world, m
  Eigen::Vector3d normal;  // unit, world, from the supporter into the supported part
};

struct PartSupport {
  bool held{false};                      // declared in the manifest: needs no support
  std::vector<SupportContact> contacts;  // with every product part, assembled pose
  std::vector<int> supporters;           // distinct supporters, ascending
  bool stable{false};                    // stable on all its supporters (or held, or the base)
};

// For every manifest part (empty for parts not in the product; the base is stable by
// definition: it stands on the table). up = -manifest.gravity. Cost: per pair of product parts
// whose boxes touch, O(down-facing x up-facing triangles) with a box test per pair.
[[nodiscard]] std::vector<PartSupport> analyse_support(const Manifest& manifest, int base,
                                                       const SupportConfig& config);

// True if `part` rests stably on the contacts from `supporters` (and the base, always in).
[[nodiscard]] bool stable_on(const Manifest& manifest, int part, const PartSupport& support,
                             const std::vector<int>& supporters, int base,
                             const SupportConfig& config);

// A minimal set of supporters (greedy) on which `part` is stable: supporters are dropped while
// the part stays stable, first those in `avoid` (parts that must go in after it), then by
// descending manifest index (the designer's later parts). Empty for a held part or the base.
// Parts of `avoid` left in the result cannot be avoided.
[[nodiscard]] std::vector<int> required_supporters(const Manifest& manifest, int part,
                                                   const PartSupport& support, int base,
                                                   const std::vector<int>& avoid,
                                                   const SupportConfig& config);

// Support in the planner's precedence (src/support_order.cpp). For each planned part, its
// required_supporters avoiding the parts outside its context (those must go in after it).
// Indexed by manifest index; empty for others.
[[nodiscard]] std::vector<std::vector<int>> rests_on_sets(
    const Manifest& manifest, const std::vector<PartSupport>& support, int base,
    const std::vector<int>& parts, const std::vector<std::vector<int>>& context,
    const SupportConfig& config);
// closure[a][b]: a must be in before b because b rests, directly or through others, on a.
[[nodiscard]] std::vector<std::vector<char>> support_closure(
    const std::vector<std::vector<int>>& rests_on);
// The parts left on a cycle of `before` (pairs over 0..n-1) once every part that can be
// ordered is removed (Kahn); empty when the constraints are acyclic.
[[nodiscard]] std::vector<int> cyclic_parts(int n, const std::vector<std::pair<int, int>>& before);

// A check of a plan against gravity that does not trust rests_on: every sequence `before`
// admits (up to `limit`, manifest indices, all parts in the product), step by step, is a
// floating one if some part, not held and not the base, is not stable_on the parts already in.
struct FloatingCount {
  long sequences{0};  // admitted sequences looked at
  long floating{0};   // of them, those placing some part where it does not rest stably
};
[[nodiscard]] FloatingCount count_floating_sequences(const Manifest& manifest,
                                                     const std::vector<std::pair<int, int>>& before,
                                                     int base, const SupportConfig& config,
                                                     std::size_t limit = 1'000'000);

// "unsupported" (error) for each product part, not held, unstable on all its supporters in the
// assembled pose.
[[nodiscard]] std::vector<GeometryIssue> support_issues(const Manifest& manifest,
                                                        const std::vector<PartSupport>& support);

}  // namespace hybridcell::planning
