// Batched camera-projector ray solver (see triangulation_solver.hpp for why batches, and
// include/inspect3d/sl/triangulation.hpp for the method). Every loop over the batch is
// branch-free so that it vectorizes; rejected rays are masked, not skipped.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sl/triangulation_solver.hpp"

namespace inspect3d::sl::detail {

namespace {

constexpr double kTiny = 1e-300;  // divisor floor; the quotient is masked where it matters
constexpr double kMinZ = 1e-9;    // mm: points closer to the projector plane are "behind" it

struct ProjectionAlong {
  double u, v, du, dv;  ///< projector pixel of X and its derivative along the ray
};

// (u, v) = K * distort(X.xy / X.z) and d(u, v)/dt for X(t) = X + t (dx, dy, dz). The distortion
// is PinholeModel::distort (Brown-Conrady; all-zero coefficients give the pinhole), differentiated
// by the chain rule. Requires Z > 0 (callers mask).
inline ProjectionAlong project_along(const ProjectorIntrinsics& P, double X, double Y, double Z,
                                     double dx, double dy, double dz) {
  const double iz = 1.0 / Z;
  const double a = X * iz, b = Y * iz;
  const double da = (dx - a * dz) * iz, db = (dy - b * dz) * iz;
  const double r2 = a * a + b * b, dr2 = 2.0 * (a * da + b * db);
  const double radial = 1.0 + r2 * (P.k1 + r2 * (P.k2 + r2 * P.k3));
  const double dradial = (P.k1 + r2 * (2.0 * P.k2 + 3.0 * r2 * P.k3)) * dr2;
  const double dab = da * b + a * db;
  const double xd = a * radial + 2.0 * P.p1 * a * b + P.p2 * (r2 + 2.0 * a * a);
  const double yd = b * radial + P.p1 * (r2 + 2.0 * b * b) + 2.0 * P.p2 * a * b;
  const double dxd = da * radial + a * dradial + 2.0 * P.p1 * dab + P.p2 * (dr2 + 4.0 * a * da);
  const double dyd = db * radial + b * dradial + P.p1 * (dr2 + 4.0 * b * db) + 2.0 * P.p2 * dab;
  return {P.fx * xd + P.skew * yd + P.cx, P.fy * yd + P.cy, P.fx * dxd + P.skew * dyd, P.fy * dyd};
}

// Weighted least-squares intersection with the distortion-free planes n . X = 0,
// n_up = (fx, s, cx - up), n_vp = (0, fy, cy - vp): t = -sum w a b / sum w b^2 with a = n.o,
// b = n.d (the pixel residual is n.X / X.z). Exact for one axis without distortion, where also
// J = b / X.z, so info = sum w J^2 = sum w b^2 / z^2.
void intersect_planes(const Eigen::Vector3d& o, const ProjectorIntrinsics& P, const SolverLimits& L,
                      RayBatch& b, double* info) {
  const double nu_xy2 = P.fx * P.fx + P.skew * P.skew, nv_y2 = P.fy * P.fy;
  const double au0 = P.fx * o.x() + P.skew * o.y(), av0 = P.fy * o.y();
  for (int k = 0; k < b.n; ++k) {
    const double nuz = P.cx - b.up[k], nvz = P.cy - b.vp[k];
    const double au = au0 + nuz * o.z(), bu = P.fx * b.dx[k] + P.skew * b.dy[k] + nuz * b.dz[k];
    const double av = av0 + nvz * o.z(), bv = P.fy * b.dy[k] + nvz * b.dz[k];
    // sin^2 of the ray-plane angle = (n.d)^2 / |n|^2; the best-conditioned axis must pass.
    // Branch-free (bitwise & and |; divisors clamped instead of selected, because a select
    // feeding a division becomes a branch that could trap): the loop vectorizes.
    const bool u_ok = (b.wu[k] > 0) & (bu * bu >= L.sin2_min_angle * (nu_xy2 + nuz * nuz));
    const bool v_ok = (b.wv[k] > 0) & (bv * bv >= L.sin2_min_angle * (nv_y2 + nvz * nvz));
    const bool ok = u_ok | v_ok;
    const double den = b.wu[k] * bu * bu + b.wv[k] * bv * bv;
    const double q = -(b.wu[k] * au * bu + b.wv[k] * av * bv) / std::max(den, kTiny);
    const double t = ok ? q : 0.0;
    const double z = o.z() + t * b.dz[k];
    b.t[k] = t;
    info[k] = den / (z * z);
    b.reject[k] = ok ? RayReject::None : RayReject::Parallel;
  }
}

// 1-D Gauss-Newton on the full projection (Newton when one axis); all rays of the batch iterate
// until every step is below tolerance. Rays that leave the projector's front side or do not
// settle within max_iterations are NotConverged.
void gauss_newton(const Eigen::Vector3d& o, const ProjectorIntrinsics& P, const SolverLimits& L,
                  RayBatch& b, double* info) {
  double step[kBatch];
  bool lost[kBatch] = {};
  b.iterations = 0;
  for (int it = 1; it <= L.max_iterations; ++it) {
    b.iterations = it;
    bool pending = false;
    for (int k = 0; k < b.n; ++k) {
      const double t = b.t[k];
      const double X = o.x() + t * b.dx[k], Y = o.y() + t * b.dy[k], Z = o.z() + t * b.dz[k];
      const bool live = b.reject[k] == RayReject::None;
      const bool front = Z > kMinZ;
      const ProjectionAlong p =
          project_along(P, X, Y, std::max(Z, kMinZ), b.dx[k], b.dy[k], b.dz[k]);
      const double ru = p.u - b.up[k], rv = p.v - b.vp[k];
      const double h = b.wu[k] * p.du * p.du + b.wv[k] * p.dv * p.dv;
      const bool solvable = front & (h > 0);
      const bool move = live & solvable;
      const double q = -(b.wu[k] * p.du * ru + b.wv[k] * p.dv * rv) / std::max(h, kTiny);
      const double s = move ? q : 0.0;
      b.t[k] = t + s;
      step[k] = s;
      info[k] = h;
      lost[k] = lost[k] | (live & !solvable);
      pending = pending | !(std::abs(s) < L.step_tol);
    }
    if (!pending) break;
  }
  for (int k = 0; k < b.n; ++k) {
    const bool failed = lost[k] | !(std::abs(step[k]) < L.step_tol);
    if (b.reject[k] == RayReject::None && failed) b.reject[k] = RayReject::NotConverged;
  }
}

// Range check and sigma_t = 1 / sqrt(sum w J^2) (first-order propagation).
void finish(const Eigen::Vector3d& o, const SolverLimits& L, RayBatch& b, const double* info) {
  for (int k = 0; k < b.n; ++k) {
    b.sigma_t[k] =
        b.unknown_sigma[k] ? std::numeric_limits<double>::quiet_NaN() : 1.0 / std::sqrt(info[k]);
    if (b.reject[k] != RayReject::None) continue;
    const double t = b.t[k], z = o.z() + t * b.dz[k];
    if (!(z > 1e-9 && t >= L.min_range && t <= L.max_range))
      b.reject[k] = RayReject::OutOfRange;
    else if (b.sigma_t[k] > L.max_sigma)
      b.reject[k] = RayReject::TooUncertain;
  }
}

}  // namespace

void solve_batch(const Eigen::Vector3d& o, const ProjectorIntrinsics& P, const SolverLimits& L,
                 RayBatch& b) {
  double info[kBatch];
  b.iterations = 0;
  intersect_planes(o, P, L, b, info);
  bool two_axes = false;
  for (int k = 0; k < b.n; ++k) two_axes = two_axes || (b.wu[k] > 0 && b.wv[k] > 0);
  // Without distortion one plane is exact; two axes need the reprojection least squares.
  if (P.distorted || two_axes) gauss_newton(o, P, L, b, info);
  finish(o, L, b, info);
}

}  // namespace inspect3d::sl::detail
