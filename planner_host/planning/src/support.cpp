#include "hybridcell/planning/support.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hybridcell::planning {

namespace {

constexpr double kMinUp = 0.2;             // a supporting face's normal . up, at least
constexpr double kAntiparallel = 0.999;    // touching faces face each other within ~2.6 degrees
constexpr double kMinOverlapArea = 1e-12;  // m^2: corner or edge touches are no contact

struct Face {
  Eigen::Vector3d a, b, c, n;
  Bounds box;
};

std::vector<Face> faces(const PartSpec& p, const Eigen::Vector3d& up, bool facing_up) {
  std::vector<Face> out;
  for (const Triangle& t : p.mesh.triangles) {
    Face f{p.pose * p.mesh.vertices[t[0]],
           p.pose * p.mesh.vertices[t[1]],
           p.pose * p.mesh.vertices[t[2]],
           Eigen::Vector3d::Zero(),
           {}};
    const Eigen::Vector3d n = (f.b - f.a).cross(f.c - f.a);
    if (!(n.norm() > 0.0)) continue;
    f.n = n.normalized();
    if (facing_up ? f.n.dot(up) < kMinUp : f.n.dot(up) > -kMinUp) continue;
    for (const Eigen::Vector3d* v : {&f.a, &f.b, &f.c}) f.box.add(*v);
    out.push_back(f);
  }
  return out;
}

bool near(const Bounds& a, const Bounds& b, double gap) {
  return (a.min.array() <= b.max.array() + gap).all() &&
         (b.min.array() <= a.max.array() + gap).all();
}

using Polygon = std::vector<Eigen::Vector2d>;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double signed_area(const Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) a += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

// Sutherland-Hodgman: `subject` clipped by the convex, counter-clockwise `clip`.
Polygon clip_convex(Polygon subject, const Polygon& clip) {
  for (std::size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Eigen::Vector2d& p = clip[e];
    const Eigen::Vector2d d = clip[(e + 1) % clip.size()] - p;
    const auto inside = [&](const Eigen::Vector2d& x) { return cross2(d, x - p) >= 0.0; };
    Polygon out;
    for (std::size_t i = 0; i < subject.size(); ++i) {
      const Eigen::Vector2d& s = subject[i];
      const Eigen::Vector2d& t = subject[(i + 1) % subject.size()];
      if (inside(s)) out.push_back(s);
      if (inside(s) != inside(t)) {
        const double ds = cross2(d, s - p);
        const double dt = cross2(d, t - p);
        out.push_back(s + (t - s) * (ds / (ds - dt)));
      }
    }
    subject = std::move(out);
  }
  return subject;
}

// Two unit vectors spanning the plane normal to n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> plane_basis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d seed =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = n.cross(seed).normalized();
  return {u, n.cross(u)};
}

// Contact points of q's down-facing face on p's up-facing face, appended to `out`.
void touch(const Face& fq, const Face& fp, int supporter, double gap,
           std::vector<SupportContact>& out) {
  if (fq.n.dot(fp.n) > -kAntiparallel || std::abs((fq.a - fp.a).dot(fp.n)) > gap ||
      !near(fq.box, fp.box, gap))
    return;
  // Named vectors, not a structured binding: clang 14 cannot capture those in a lambda.
  const std::pair<Eigen::Vector3d, Eigen::Vector3d> basis = plane_basis(fp.n);
  const Eigen::Vector3d& u = basis.first;
  const Eigen::Vector3d& v = basis.second;
  const auto flat = [&](const Eigen::Vector3d& x) {
    return Eigen::Vector2d((x - fp.a).dot(u), (x - fp.a).dot(v));
  };
  Polygon q = {flat(fq.a), flat(fq.b), flat(fq.c)};
  Polygon p = {flat(fp.a), flat(fp.b), flat(fp.c)};
  if (signed_area(p) < 0.0) std::reverse(p.begin(), p.end());
  const Polygon overlap = clip_convex(q, p);
  if (overlap.size() < 3 || std::abs(signed_area(overlap)) < kMinOverlapArea) return;
  for (const Eigen::Vector2d& x : overlap)
    out.push_back({supporter, fp.a + x.x() * u + x.y() * v, fp.n});
}

// Convex hull (Andrew's monotone chain), counter-clockwise.
Polygon hull(Polygon pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  Polygon h(2 * pts.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    while (k >= 2 && cross2(h[k - 1] - h[k - 2], pts[i] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i];
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross2(h[k - 1] - h[k - 2], pts[i - 1] - h[k - 2]) <= 0.0) --k;
    h[k++] = pts[i - 1];
  }
  h.resize(k - 1);
  return h;
}

bool balances_gravity(const std::vector<const SupportContact*>& contacts, const Eigen::Vector3d& up,
                      double friction_angle) {
  const auto [u, v] = plane_basis(up);
  std::vector<double> angles;
  for (const SupportContact* c : contacts) {
    if (c->normal.dot(up) >= std::cos(friction_angle)) return true;
    angles.push_back(std::atan2(c->normal.dot(v), c->normal.dot(u)));
  }
  // Inclined faces only: they must lean in from every side (no half-plane holds all of them).
  std::sort(angles.begin(), angles.end());
  angles.erase(std::unique(angles.begin(), angles.end(),
                           [](double a, double b) { return std::abs(a - b) < 1e-9; }),
               angles.end());
  if (angles.size() < 2) return false;
  double widest = angles.front() + 2.0 * std::numbers::pi - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i)
    widest = std::max(widest, angles[i] - angles[i - 1]);
  return widest < std::numbers::pi - 1e-9;
}

}  // namespace

std::vector<PartSupport> analyse_support(const Manifest& m, int base, const SupportConfig& config) {
  const Eigen::Vector3d up = -m.gravity.normalized();
  const auto n = static_cast<int>(m.parts.size());
  std::vector<std::vector<Face>> down(m.parts.size());
  std::vector<std::vector<Face>> upward(m.parts.size());
  std::vector<Bounds> boxes(m.parts.size());
  for (int i = 0; i < n; ++i) {
    const PartSpec& p = m.parts[static_cast<std::size_t>(i)];
    if (!p.in_product) continue;
    down[static_cast<std::size_t>(i)] = faces(p, up, false);
    upward[static_cast<std::size_t>(i)] = faces(p, up, true);
    boxes[static_cast<std::size_t>(i)] = bounds_of(p.mesh, p.pose);
  }
  std::vector<PartSupport> out(m.parts.size());
  for (int q = 0; q < n; ++q) {
    const PartSpec& pq = m.parts[static_cast<std::size_t>(q)];
    if (!pq.in_product) continue;
    PartSupport& s = out[static_cast<std::size_t>(q)];
    s.held = !pq.held.empty();
    for (int p = 0; p < n; ++p) {
      if (p == q || !m.parts[static_cast<std::size_t>(p)].in_product ||
          !near(boxes[static_cast<std::size_t>(q)], boxes[static_cast<std::size_t>(p)],
                config.contact_gap_m))
        continue;
      const std::size_t before = s.contacts.size();
      for (const Face& fq : down[static_cast<std::size_t>(q)]) {
        for (const Face& fp : upward[static_cast<std::size_t>(p)])
          touch(fq, fp, p, config.contact_gap_m, s.contacts);
      }
      if (s.contacts.size() > before) s.supporters.push_back(p);
    }
    s.stable = q == base || s.held || stable_on(m, q, s, s.supporters, base, config);
  }
  return out;
}

bool stable_on(const Manifest& m, int part, const PartSupport& support,
               const std::vector<int>& supporters, int base, const SupportConfig& config) {
  const Eigen::Vector3d up = -m.gravity.normalized();
  std::vector<const SupportContact*> used;
  for (const SupportContact& c : support.contacts) {
    if (c.supporter == base ||
        std::find(supporters.begin(), supporters.end(), c.supporter) != supporters.end())
      used.push_back(&c);
  }
  if (used.empty() || !balances_gravity(used, up, config.friction_angle_rad)) return false;
  const auto [u, v] = plane_basis(up);
  Polygon pts;
  for (const SupportContact* c : used) pts.emplace_back(c->point.dot(u), c->point.dot(v));
  const Polygon h = hull(pts);
  if (h.size() < 3 || signed_area(h) < kMinOverlapArea) return false;
  const PartSpec& p = m.parts[static_cast<std::size_t>(part)];
  const Eigen::Vector3d com = p.pose * volume_centroid(p.mesh);
  const Eigen::Vector2d c(com.dot(u), com.dot(v));
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Eigen::Vector2d e = h[(i + 1) % h.size()] - h[i];
    if (cross2(e, c - h[i]) < config.com_margin_m * e.norm()) return false;
  }
  return true;
}

std::vector<int> required_supporters(const Manifest& m, int part, const PartSupport& support,
                                     int base, const std::vector<int>& avoid,
                                     const SupportConfig& config) {
  if (part == base || support.held) return {};
  std::vector<int> kept = support.supporters;
  std::vector<int> order = kept;  // drop candidates: `avoid` first, then later manifest parts
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool av = std::find(avoid.begin(), avoid.end(), a) != avoid.end();
    const bool bv = std::find(avoid.begin(), avoid.end(), b) != avoid.end();
    return av != bv ? av : a > b;
  });
  for (int drop : order) {
    if (drop == base) continue;  // always in: costs nothing to keep
    std::vector<int> trial;
    for (int k : kept) {
      if (k != drop) trial.push_back(k);
    }
    if (stable_on(m, part, support, trial, base, config)) kept = std::move(trial);
  }
  kept.erase(std::remove(kept.begin(), kept.end(), base), kept.end());
  return kept;
}

std::vector<GeometryIssue> support_issues(const Manifest& m,
                                          const std::vector<PartSupport>& support) {
  std::vector<GeometryIssue> out;
  for (std::size_t i = 0; i < m.parts.size(); ++i) {
    const PartSpec& p = m.parts[i];
    if (!p.in_product || support[i].stable) continue;
    const std::string why = support[i].contacts.empty()
                                ? "rests on no part below it (no face touches it from below)"
                                : "is not stable on the parts below it (its centre of mass lies "
                                  "outside their support, or they slope away)";
    out.push_back({IssueSeverity::kError, "unsupported", p.name, p.mesh_file,
                   model::issue_prefix(m, p) + why +
                       " in the assembled pose; if a fixture or a person holds it, declare "
                       "\"held\": \"fixture\" or \"human\""});
  }
  return out;
}

}  // namespace hybridcell::planning
