#include "cloud/ransac_shapes.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "cloud/cloud_checks.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::cloud::detail {
namespace {

bool radius_ok(double r, double lo, double hi) { return std::isfinite(r) && r >= lo && r <= hi; }

// Gauss-Newton on residuals f(params) with a central-difference Jacobian; few parameters, so
// the numeric Jacobian costs little next to the residuals themselves.
template <int N, class F>
Eigen::Matrix<double, N, 1> gauss_newton(Eigen::Matrix<double, N, 1> x,
                                         const std::vector<size_t>& in, F residual, int iterations,
                                         double step) {
  using Vec = Eigen::Matrix<double, N, 1>;
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix<double, N, N> jtj = Eigen::Matrix<double, N, N>::Zero();
    Vec jtf = Vec::Zero();
    for (const size_t i : in) {
      Eigen::Matrix<double, 1, N> j;
      for (int k = 0; k < N; ++k) {
        Vec a = x, b = x;
        a[k] += step, b[k] -= step;
        j[k] = (residual(a, i) - residual(b, i)) / (2.0 * step);
      }
      jtj.noalias() += j.transpose() * j;
      jtf.noalias() += j.transpose() * residual(x, i);
    }
    const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(jtj);
    if (ldlt.info() != Eigen::Success) break;
    const Vec dx = ldlt.solve(-jtf);
    if (!dx.allFinite()) break;
    x += dx;
    if (dx.norm() < 1e-12 * (1.0 + x.norm())) break;
  }
  return x;
}

}  // namespace

double normal_cos(const RansacParams& p, const CentredPoints& pts) {
  return p.normal_threshold_rad > 0.0 && !pts.n.empty() ? std::cos(p.normal_threshold_rad) : 0.0;
}

std::optional<PlaneModel> PlaneShape::hypothesis(const CentredPoints& pts, const size_t* s) const {
  const Eigen::Vector3d &a = pts.p[s[0]], &b = pts.p[s[1]], &c = pts.p[s[2]];
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double scale = (b - a).squaredNorm() + (c - a).squaredNorm();
  if (!(n.norm() > 1e-9 * scale)) return std::nullopt;  // collinear sample
  PlaneModel m{n.normalized(), 0.0};
  m.d = -m.normal.dot(a);
  if (admissible && !admissible(m)) return std::nullopt;
  return m;
}

// Total least squares: the plane through the inliers' mean with the PCA normal.
std::optional<PlaneModel> PlaneShape::refit(const PlaneModel& m, const CentredPoints& pts,
                                            const std::vector<size_t>& in) const {
  if (in.size() < 3) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const size_t i : in) mean += pts.p[i];
  mean /= static_cast<double>(in.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const size_t i : in) cov.noalias() += (pts.p[i] - mean) * (pts.p[i] - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success) return std::nullopt;
  Eigen::Vector3d n = eig.eigenvectors().col(0);
  if (n.dot(m.normal) < 0.0) n = -n;  // keep the hypothesis' orientation
  PlaneModel out{n, -n.dot(mean)};
  if (admissible && !admissible(out)) return std::nullopt;
  return out;
}

// The centre is equidistant from the 4 points: 2 (p_i - p_0) . c = |p_i|^2 - |p_0|^2.
std::optional<SphereModel> SphereShape::hypothesis(const CentredPoints& pts,
                                                   const size_t* s) const {
  Eigen::Matrix3d a;
  Eigen::Vector3d b;
  const Eigen::Vector3d& p0 = pts.p[s[0]];
  for (int r = 0; r < 3; ++r) {
    const Eigen::Vector3d& pi = pts.p[s[r + 1]];
    a.row(r) = 2.0 * (pi - p0).transpose();
    b[r] = pi.squaredNorm() - p0.squaredNorm();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return std::nullopt;  // coplanar sample
  SphereModel m{lu.solve(b), 0.0};
  m.radius = (p0 - m.centre).norm();
  if (!m.centre.allFinite() || !radius_ok(m.radius, min_radius, max_radius)) return std::nullopt;
  return m;
}

// Geometric least squares sum (|p - c| - r)^2, Gauss-Newton from the current model.
std::optional<SphereModel> SphereShape::refit(const SphereModel& m, const CentredPoints& pts,
                                              const std::vector<size_t>& in) const {
  if (in.size() < 4) return std::nullopt;
  Eigen::Vector4d x(m.centre.x(), m.centre.y(), m.centre.z(), m.radius);
  const auto f = [&](const Eigen::Vector4d& q, size_t i) {
    return (pts.p[i] - q.head<3>()).norm() - q[3];
  };
  x = gauss_newton<4>(x, in, f, 10, 1e-6 * (1.0 + m.radius));
  SphereModel out{x.head<3>(), x[3]};
  if (!x.allFinite() || !radius_ok(out.radius, min_radius, max_radius)) return std::nullopt;
  return out;
}

// PCL's construction: axis = n1 x n2; in the plane normal to it, the axis is where the two
// normal lines p + t n cross; the radius is the mean distance of the two points to it.
std::optional<CylinderModel> CylinderShape::hypothesis(const CentredPoints& pts,
                                                       const size_t* s) const {
  const Eigen::Vector3d &p1 = pts.p[s[0]], &p2 = pts.p[s[1]], &n1 = pts.n[s[0]], &n2 = pts.n[s[1]];
  Eigen::Vector3d axis = n1.cross(n2);
  if (!(axis.norm() > 1e-3)) return std::nullopt;  // (anti)parallel or missing normals
  axis.normalize();
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  Eigen::Matrix2d a;
  a << n1.dot(u), -n2.dot(u), n1.dot(v), -n2.dot(v);
  const Eigen::Vector2d rhs((p2 - p1).dot(u), (p2 - p1).dot(v));
  if (!(std::abs(a.determinant()) > 1e-9)) return std::nullopt;
  const double t = a.inverse().row(0).dot(rhs);
  Eigen::Vector3d centre = p1 + t * n1;
  centre -= centre.dot(axis) * axis;  // any axis point; the one in the plane through 0
  CylinderModel m{centre, axis, 0.0};
  const auto dist = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d e = p - centre;
    return (e - e.dot(axis) * axis).norm();
  };
  m.radius = 0.5 * (dist(p1) + dist(p2));
  if (!radius_ok(m.radius, min_radius, max_radius)) return std::nullopt;
  return m;
}

// Geometric least squares over (axis tilt alpha, beta; axis shift gamma, delta; radius).
std::optional<CylinderModel> CylinderShape::refit(const CylinderModel& m, const CentredPoints& pts,
                                                  const std::vector<size_t>& in) const {
  if (in.size() < 5) return std::nullopt;
  const Eigen::Vector3d u = m.axis.unitOrthogonal(), v = m.axis.cross(u);
  const auto model_of = [&](const Eigen::Matrix<double, 5, 1>& q) {
    return CylinderModel{m.point + q[2] * u + q[3] * v, (m.axis + q[0] * u + q[1] * v).normalized(),
                         q[4]};
  };
  const auto f = [&](const Eigen::Matrix<double, 5, 1>& q, size_t i) {
    const CylinderModel c = model_of(q);
    const Eigen::Vector3d e = pts.p[i] - c.point;
    return (e - e.dot(c.axis) * c.axis).norm() - c.radius;
  };
  Eigen::Matrix<double, 5, 1> x;
  x << 0, 0, 0, 0, m.radius;
  x = gauss_newton<5>(x, in, f, 10, 1e-7 * (1.0 + m.radius));
  CylinderModel out = model_of(x);
  if (!x.allFinite() || !radius_ok(out.radius, min_radius, max_radius)) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const size_t i : in) mean += pts.p[i];
  mean /= static_cast<double>(in.size());
  out.point += (mean - out.point).dot(out.axis) * out.axis;  // the axis point nearest the mean
  return out;
}

CentredPoints centred_points(const PointCloud& cloud, bool with_normals) {
  CentredPoints pts;
  pts.shift = mean_position(cloud);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!usable(cloud, i)) continue;
    pts.p.push_back(cloud.positions[i].cast<double>() - pts.shift);
    if (with_normals) pts.n.push_back(cloud.normals[i].cast<double>());
    pts.ids.push_back(static_cast<std::uint32_t>(i));
  }
  pts.shift += cloud.origin;
  return pts;
}

void check_ransac_params(const RansacParams& p, const std::string& where) {
  check_param(where, "threshold_mm", p.threshold_mm, 1e-300);
  check_param(where, "max_iterations", p.max_iterations, 1);
  check_param(where, "confidence", p.confidence, 1e-12);
  if (!(p.confidence < 1.0)) throw InputError(where + ": confidence must be < 1");
  check_param(where, "refit_rounds", p.refit_rounds, 0);
  check_param(where, "normal_threshold_rad", p.normal_threshold_rad, 0);
  check_param(where, "min_radius_mm", p.min_radius_mm, 0);
  if (std::isnan(p.max_radius_mm) || p.max_radius_mm < p.min_radius_mm) {
    throw InputError(where + ": max_radius_mm = " + format_number(p.max_radius_mm) +
                     " (must be >= min_radius_mm)");
  }
}

}  // namespace inspect3d::cloud::detail
