// Algorithm 1 of the paper: one WEOPA fit from a start.
#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "hybridcell/parts/weopa.hpp"

namespace hybridcell::parts {
namespace {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

struct Correspondences {
  Points p, y;                  // transformed scan point, matched model point
  std::vector<double> w, d2, scratch;
  std::vector<std::uint32_t> index;  // model point matched last time: the next search's first bound
  double error = 0;             // weighted mean of d2 over inliers
  double rms_unweighted = 0;
  double inlier_d2 = 0;         // trimming threshold
};

void match(const Points& scan, const std::vector<double>& weights, const KdTree& model,
           const Similarity& t, double trim, Correspondences& c) {
  const std::size_t n = scan.size();
  const bool hinted = c.index.size() == n;
  c.p.resize(n); c.y.resize(n); c.w.resize(n); c.d2.resize(n); c.index.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    c.p[i] = t.apply(scan[i]);
    // Between steps the scan moves little: last step's match bounds the search (same answer, fewer nodes).
    const Neighbour nb = hinted ? model.nearest(c.p[i], c.index[i]) : model.nearest(c.p[i]);
    c.index[i] = nb.index;
    c.y[i] = model.points()[nb.index];
    c.d2[i] = nb.squared_distance;
    c.w[i] = weights.empty() ? 1.0 : weights[i];
  }
  // Trimmed least squares: the quantile of the squared distances bounds the inliers.
  std::vector<double>& sorted = c.scratch;
  sorted.assign(c.d2.begin(), c.d2.end());
  const auto keep = static_cast<std::size_t>(std::ceil((1.0 - trim) * static_cast<double>(n)));
  const std::size_t k = std::clamp<std::size_t>(keep, 1, n) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  c.inlier_d2 = sorted[k];
  double sw = 0, swd = 0, sd = 0;
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (c.d2[i] > c.inlier_d2) { c.w[i] = 0; continue; }
    sw += c.w[i]; swd += c.w[i] * c.d2[i]; sd += c.d2[i]; ++m;
  }
  c.error = sw > 0 ? swd / sw : 0;
  c.rms_unweighted = m > 0 ? std::sqrt(sd / static_cast<double>(m)) : 0;
}

// One step on (omega, tau, sigma) about the inlier centroid c. The error is measured in the scan's
// own units (divided by s^2): otherwise shrinking the scan would shrink its noise and bias s low.
// Residual after the step, up to the factor e^-sigma: r_i = Exp(omega) q_i + e^-sigma (c - y_i) + tau,
// q_i = p_i - c. Returns true for a Newton step, false for Gauss-Newton.
bool step(const Correspondences& cs, const WeopaConfig& cfg, Similarity& t) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  double sw = 0;
  for (std::size_t i = 0; i < cs.p.size(); ++i) { c += cs.w[i] * cs.p[i]; sw += cs.w[i]; }
  if (!(sw > 0)) return false;
  c /= sw;
  // Per point the Jacobian of r_i in (omega, tau, sigma) is J_i = [-[q]x | I | m] (m = y_i - c), so
  // J^T W J, J^T W r and the second-order terms r . d2r (rotation: 1/2 omega x (omega x q); scale:
  // e^-sigma (c - y)) are assembled from weighted sums of q, m, r and their products: a few dozen
  // flops per point instead of a 7x3 by 3x7 product (the step was ~15 % of identification).
  double s_w = 0, s_qq2 = 0, s_mm = 0, s_mr = 0, s_rq = 0;
  Eigen::Vector3d s_q = Eigen::Vector3d::Zero(), s_m = Eigen::Vector3d::Zero(), s_r = Eigen::Vector3d::Zero();
  Eigen::Vector3d s_qxm = Eigen::Vector3d::Zero(), s_qxr = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s_qqt = Eigen::Matrix3d::Zero(), s_rqt = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < cs.p.size(); ++i) {
    const double w = cs.w[i];
    if (w == 0) continue;
    const Eigen::Vector3d q = cs.p[i] - c, r = cs.p[i] - cs.y[i], m = cs.y[i] - c;
    const Eigen::Vector3d wq = w * q;
    s_w += w;
    s_q += wq;
    s_qq2 += wq.dot(q);
    s_qqt.noalias() += wq * q.transpose();
    s_qxm += wq.cross(m);
    s_qxr += wq.cross(r);
    s_rqt.noalias() += r * wq.transpose();
    s_rq += r.dot(wq);
    s_m += w * m;
    s_r += w * r;
    s_mm += w * m.squaredNorm();
    s_mr += w * m.dot(r);
  }
  Mat7 jtj = Mat7::Zero(), second = Mat7::Zero();
  Vec7 g = Vec7::Zero();
  jtj.block<3, 3>(0, 0) = s_qq2 * Eigen::Matrix3d::Identity() - s_qqt;  // sum w [q]x^T [q]x
  jtj.block<3, 3>(0, 3) = skew(s_q);                                   // sum w [q]x
  jtj.block<3, 3>(3, 0) = skew(s_q).transpose();
  jtj.block<3, 1>(0, 6) = s_qxm;
  jtj.block<1, 3>(6, 0) = s_qxm.transpose();
  jtj.block<3, 3>(3, 3) = s_w * Eigen::Matrix3d::Identity();
  jtj.block<3, 1>(3, 6) = s_m;
  jtj.block<1, 3>(6, 3) = s_m.transpose();
  jtj(6, 6) = s_mm;
  g.head<3>() = s_qxr;
  g.segment<3>(3) = s_r;
  g(6) = s_mr;
  second.block<3, 3>(0, 0) = 0.5 * (s_rqt + s_rqt.transpose()) - s_rq * Eigen::Matrix3d::Identity();
  second(6, 6) = -s_mr;
  if (!cfg.estimate_scale) {
    jtj.row(6).setZero(); jtj.col(6).setZero(); jtj(6, 6) = 1;
    second.row(6).setZero(); second.col(6).setZero();
    g(6) = 0;
  }
  Vec7 delta;
  bool newton = false;
  const Mat7 h = jtj + second;
  Eigen::LLT<Mat7> llt(h);
  if (llt.info() == Eigen::Success && h.diagonal().minCoeff() > 0) {
    delta = -llt.solve(g);
    newton = delta.allFinite();
  }
  if (!newton) {
    Mat7 damped = jtj;
    damped.diagonal().array() += 1e-12 + 1e-9 * jtj.diagonal().maxCoeff();
    delta = -damped.ldlt().solve(g);
    if (!delta.allFinite()) return false;
  }
  Eigen::Vector3d omega = delta.head<3>();
  if (omega.norm() > cfg.max_rotation_step_rad) omega *= cfg.max_rotation_step_rad / omega.norm();
  const double sigma = std::clamp(delta(6), -cfg.max_log_scale_step, cfg.max_log_scale_step);
  const Eigen::Matrix3d dr = exp_so3(omega);
  const double new_scale = std::clamp(std::exp(sigma) * t.scale, cfg.min_scale, cfg.max_scale);
  const double applied = new_scale / t.scale;
  t.translation = applied * (dr * (t.translation - c) + delta.segment<3>(3)) + c;
  t.rotation = dr * t.rotation;
  t.scale = new_scale;
  // Re-orthonormalise so round-off never accumulates into a non-rotation.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(t.rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
  t.rotation = svd.matrixU() * svd.matrixV().transpose();
  return newton;
}

}  // namespace

WeopaResult fit_weopa(const Points& scan, const std::vector<double>& weights, const KdTree& model,
                      const Similarity& start, const WeopaConfig& config) {
  WeopaResult r;
  if (scan.empty() || model.empty() || (!weights.empty() && weights.size() != scan.size())) return r;
  Similarity t = start;
  Correspondences cs;
  double previous = -1;
  for (int k = 0;; ++k) {
    match(scan, weights, model, t, config.trim_fraction, cs);
    const double error = cs.error / (t.scale * t.scale);
    const bool converged = previous >= 0 && std::abs(previous - error) <= config.convergence_relative * previous;
    if (converged || k >= config.max_iterations) break;
    previous = error;
    if (step(cs, config, t)) ++r.newton_steps; else ++r.gauss_newton_steps;
    r.iterations = k + 1;
  }
  r.transform = t;
  r.mse_m2 = cs.error / (t.scale * t.scale);
  r.rms_unweighted_m = cs.rms_unweighted / t.scale;
  r.valid = true;
  return r;
}

ModelCloud make_model_cloud(Points samples) {
  ModelCloud m;
  m.centroid = centroid(samples);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : samples) {
    cov += (p - m.centroid) * (p - m.centroid).transpose();
    m.radius = std::max(m.radius, (p - m.centroid).norm());
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  m.axes = es.eigenvectors().rowwise().reverse();  // largest variance first
  if (m.axes.determinant() < 0) m.axes.col(2) *= -1;
  m.tree = KdTree(std::move(samples));
  return m;
}

}  // namespace hybridcell::parts
