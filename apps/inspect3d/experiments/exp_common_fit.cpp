// Least-squares plane and sphere fits and summary statistics (exp_common.hpp).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <optional>

#include "exp_common.hpp"

namespace inspect3d::cli::exp {

namespace {

// Robust scale of residuals: 1.4826 * median |r| (the MAD of a zero-centred normal).
double robust_sigma(std::vector<double> abs_residuals) {
  if (abs_residuals.empty()) return 0.0;
  const auto mid = abs_residuals.begin() + static_cast<std::ptrdiff_t>(abs_residuals.size() / 2);
  std::nth_element(abs_residuals.begin(), mid, abs_residuals.end());
  return 1.4826 * *mid;
}

// Indices of points whose |residual| is within trim_sigmas robust sigmas.
std::vector<size_t> inlier_indices(const std::vector<double>& residuals, double trim_sigmas) {
  std::vector<double> a(residuals.size());
  for (size_t i = 0; i < a.size(); ++i) a[i] = std::abs(residuals[i]);
  const double limit = std::max(trim_sigmas * robust_sigma(a), 1e-12);
  std::vector<size_t> keep;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] <= limit) keep.push_back(i);
  return keep;
}

PlaneFit plane_tls(const std::vector<Eigen::Vector3d>& pts, const std::vector<size_t>& idx) {
  PlaneFit f;
  if (idx.size() < 3) return f;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (size_t i : idx) c += pts[i];
  c /= static_cast<double>(idx.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i : idx) scatter += (pts[i] - c) * (pts[i] - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  f.normal = eig.eigenvectors().col(0);  // smallest eigenvalue first
  if (f.normal.z() < 0) f.normal = -f.normal;
  f.centroid = c;
  f.inliers = idx.size();
  f.rms_mm = std::sqrt(std::max(eig.eigenvalues()(0), 0.0) / static_cast<double>(idx.size()));
  f.ok = true;
  return f;
}

std::vector<size_t> all_indices(size_t n) {
  std::vector<size_t> idx(n);
  for (size_t i = 0; i < n; ++i) idx[i] = i;
  return idx;
}

// |p|^2 = 2 c.p + k with r^2 = k + |c|^2 (linear in c, k); points centred for conditioning.
SphereFit sphere_algebraic(const std::vector<Eigen::Vector3d>& pts, const std::vector<size_t>& idx,
                           const Eigen::Vector3d& origin) {
  Eigen::Matrix4d AtA = Eigen::Matrix4d::Zero();
  Eigen::Vector4d Atb = Eigen::Vector4d::Zero();
  for (size_t i : idx) {
    const Eigen::Vector3d p = pts[i] - origin;
    const Eigen::Vector4d a(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    AtA += a * a.transpose();
    Atb += a * p.squaredNorm();
  }
  const Eigen::Vector4d x = AtA.ldlt().solve(Atb);
  SphereFit f;
  const double r2 = x(3) + x.head<3>().squaredNorm();
  if (!(r2 > 0) || !x.allFinite()) return f;
  f.centre = origin + x.head<3>();
  f.radius_mm = std::sqrt(r2);
  f.ok = true;
  return f;
}

// Gauss-Newton on e_i = |p_i - c| - r (de/dc = -(p - c)/|p - c|, de/dr = -1).
// Gauss-Newton on the geometric residuals |p - c| - r; with fix_radius only c moves (the
// radius column is replaced by an identity row, so its step is 0).
void sphere_refine(const std::vector<Eigen::Vector3d>& pts, const std::vector<size_t>& idx,
                   SphereFit& f, bool fix_radius) {
  for (int it = 0; it < 20; ++it) {
    Eigen::Matrix4d JtJ = Eigen::Matrix4d::Zero();
    Eigen::Vector4d Jte = Eigen::Vector4d::Zero();
    for (size_t i : idx) {
      const Eigen::Vector3d d = pts[i] - f.centre;
      const double len = d.norm();
      if (!(len > 0)) continue;
      Eigen::Vector4d j;
      j << -d / len, fix_radius ? 0.0 : -1.0;
      JtJ += j * j.transpose();
      Jte += j * (len - f.radius_mm);
    }
    if (fix_radius) JtJ(3, 3) = 1.0;
    const Eigen::Vector4d step = -JtJ.ldlt().solve(Jte);
    if (!step.allFinite()) return;
    f.centre += step.head<3>();
    f.radius_mm += step(3);
    if (step.norm() < 1e-10) break;
  }
}

std::vector<double> sphere_residuals(const std::vector<Eigen::Vector3d>& pts, const SphereFit& f) {
  std::vector<double> r(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) r[i] = (pts[i] - f.centre).norm() - f.radius_mm;
  return r;
}

}  // namespace

PlaneFit fit_plane(const std::vector<Eigen::Vector3d>& points, int trim_iterations,
                   double trim_sigmas) {
  PlaneFit f = plane_tls(points, all_indices(points.size()));
  for (int it = 0; it < trim_iterations && f.ok; ++it) {
    std::vector<double> r(points.size());
    for (size_t i = 0; i < points.size(); ++i) r[i] = f.signed_distance(points[i]);
    f = plane_tls(points, inlier_indices(r, trim_sigmas));
  }
  return f;
}

SphereFit fit_sphere(const std::vector<Eigen::Vector3d>& points, int trim_iterations,
                     double trim_sigmas, std::optional<double> radius_mm) {
  if (points.size() < 4) return {};
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (const auto& p : points) origin += p;
  origin /= static_cast<double>(points.size());
  std::vector<size_t> idx = all_indices(points.size());
  SphereFit f = sphere_algebraic(points, idx, origin);
  if (!f.ok) return f;
  const bool fixed = radius_mm.has_value();
  if (fixed) {
    // Start on the side of the points the free fit found, at the known distance from them.
    const Eigen::Vector3d out = (origin - f.centre).normalized();
    if (!out.allFinite()) return {};
    f.radius_mm = *radius_mm;
    f.centre = origin - *radius_mm * out;
  }
  sphere_refine(points, idx, f, fixed);
  for (int it = 0; it < trim_iterations; ++it) {
    idx = inlier_indices(sphere_residuals(points, f), trim_sigmas);
    if (idx.size() < 4) return {};
    sphere_refine(points, idx, f, fixed);
  }
  const std::vector<double> r = sphere_residuals(points, f);
  double ss = 0;
  for (size_t i : idx) ss += r[i] * r[i];
  f.inliers = idx.size();
  f.rms_mm = std::sqrt(ss / static_cast<double>(idx.size()));
  f.ok = std::isfinite(f.radius_mm) && f.centre.allFinite();
  return f;
}

std::vector<Eigen::Vector3d> cloud_points(const PointCloud& cloud,
                                          const std::vector<std::uint8_t>* mask) {
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i) || (mask && !(*mask)[i])) continue;
    out.push_back(cloud.positions[i].cast<double>());
  }
  return out;
}

Summary summarize(const std::vector<double>& values) {
  Summary s;
  std::vector<double> a;
  double sum = 0, ss = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    a.push_back(std::abs(v));
    sum += v;
    ss += v * v;
    s.mean_abs += std::abs(v);
    s.max_abs = std::max(s.max_abs, std::abs(v));
  }
  s.n = a.size();
  if (s.n == 0) return s;
  const double n = static_cast<double>(s.n);
  s.mean = sum / n;
  s.rms = std::sqrt(ss / n);
  s.mean_abs /= n;
  s.stddev = s.n > 1 ? std::sqrt(std::max(ss - n * s.mean * s.mean, 0.0) / (n - 1)) : 0.0;
  const auto mid = a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2);
  std::nth_element(a.begin(), mid, a.end());
  s.median_abs = *mid;
  return s;
}

nlohmann::json summary_json(const Summary& s, const std::string& suffix, double scale) {
  return {{"n", s.n},
          {"mean" + suffix, round_to(s.mean * scale, 4)},
          {"std" + suffix, round_to(s.stddev * scale, 4)},
          {"rms" + suffix, round_to(s.rms * scale, 4)},
          {"mean_abs" + suffix, round_to(s.mean_abs * scale, 4)},
          {"median_abs" + suffix, round_to(s.median_abs * scale, 4)},
          {"max_abs" + suffix, round_to(s.max_abs * scale, 4)}};
}

}  // namespace inspect3d::cli::exp
