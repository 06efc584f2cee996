// Up-only triangulation through a distorted projector (triangulation_solver.hpp): the maximum-
// likelihood point of one axis is the root of p_up(X(t)) = up (triangulation.hpp). Instead of
// Newton in t on the full projection (one division for X/Z per step), iterate on the projector's
// undistorted normalized coordinate a = X/Z: along one camera ray (a, b) = (X/Z, Y/Z) runs on a
// straight line (the ray's epipolar line, H&Z sec. 9.1), b = b0 + m (a - a0) with
//   m = db/da = (dy o_z - dz o_y) / (dx o_z - dz o_x)        (d = ray direction, o = its origin),
// so up(a) = fx xd(a, b(a)) + s yd(a, b(a)) + cx is a polynomial in a (Brown-Conrady, as
// PinholeModel::distort) and a Newton step costs one division. At the root
//   t = (a o_z - o_x) / (dx - a dz),   da/dt = (dx o_z - dz o_x) / Z^2,
// and dt/dup = 1 / (|dup/da| |da/dt|) gives sigma_t as the general solver's 1 / sqrt(w J^2).
// The step test is the general solver's |step along the ray| < step_tolerance_mm, with the step
// in t taken to first order, |da| Z0^2 / |dx o_z - dz o_x| at the start depth Z0 (Newton steps
// near the root change Z by far less than 1 %). Loops run over the whole chunk without branches,
// so the out-of-order core overlaps the division latencies of different rays (GCC 12 does not
// vectorize the Newton loop; the final loop is).
#include <algorithm>
#include <cmath>

#include "sl/triangulation_solver.hpp"

namespace inspect3d::sl::detail {

namespace {

constexpr double kTiny = 1e-300;  // divisor floor; the quotient is masked where it matters

// x moved away from 0 by kTiny, keeping its sign (a no-op for any normal x). Arithmetic instead
// of a select, because GCC turns a select feeding a division into a branch.
inline double nonzero(double x) { return x + std::copysign(kTiny, x); }

struct Line {  // per ray: the epipolar line and the first-order mm-per-unit-a factor
  double a0[UpChunk::kSize], b0[UpChunk::kSize], m[UpChunk::kSize], qa[UpChunk::kSize];
  double mm_per_a[UpChunk::kSize];
};

void start_lines(const Eigen::Vector3d& o, int n, const double* dx, const double* dy,
                 const double* dz, const UpChunk& c, Line& l) {
  const double ox = o.x(), oy = o.y(), oz = o.z();
  for (int k = 0; k < n; ++k) {
    const double Z = std::fmax(oz + c.t[k] * dz[k], 1e-9);  // fmax: no branch
    const double qa = dx[k] * oz - dz[k] * ox, qb = dy[k] * oz - dz[k] * oy;
    const double qa_s = nonzero(qa);  // qa ~ 0: the ray lies in a column plane, masked
    l.a0[k] = (ox + c.t[k] * dx[k]) / Z;
    l.b0[k] = (oy + c.t[k] * dy[k]) / Z;
    l.m[k] = qb / qa_s;
    l.qa[k] = qa_s;
    l.mm_per_a[k] = Z * Z / std::abs(qa_s);
  }
}

}  // namespace

void refine_up_distorted(const Eigen::Vector3d& o, const ProjectorIntrinsics& P,
                         const SolverLimits& L, int n, const double* dx, const double* dy,
                         const double* dz, const float* up, UpChunk& c) {
  Line l;
  start_lines(o, n, dx, dy, dz, c, l);
  double a[UpChunk::kSize], dup_da[UpChunk::kSize], step_mm[UpChunk::kSize];
  std::copy_n(l.a0, n, a);
  std::fill_n(step_mm, n, 0.0);
  for (int it = 1; it <= L.max_iterations; ++it) {
    bool pending = false;
    for (int k = 0; k < n; ++k) {
      const double x = a[k], y = l.b0[k] + l.m[k] * (x - l.a0[k]), m = l.m[k];
      const double r2 = x * x + y * y, dr2 = 2.0 * (x + y * m);
      const double radial = 1.0 + r2 * (P.k1 + r2 * (P.k2 + r2 * P.k3));
      const double dradial = (P.k1 + r2 * (2.0 * P.k2 + 3.0 * r2 * P.k3)) * dr2;
      const double xd = x * radial + 2.0 * P.p1 * x * y + P.p2 * (r2 + 2.0 * x * x);
      const double yd = y * radial + P.p1 * (r2 + 2.0 * y * y) + 2.0 * P.p2 * x * y;
      const double dxy = y + x * m;  // d(x y)/da
      const double dxd = radial + x * dradial + 2.0 * P.p1 * dxy + P.p2 * (dr2 + 4.0 * x);
      const double dyd = m * radial + y * dradial + P.p1 * (dr2 + 4.0 * y * m) + 2.0 * P.p2 * dxy;
      const double u = P.fx * xd + P.skew * yd + P.cx;
      const double du = P.fx * dxd + P.skew * dyd;
      const double s = -(u - static_cast<double>(up[k])) / nonzero(du);
      a[k] = x + s;
      dup_da[k] = du;
      step_mm[k] = std::abs(s) * l.mm_per_a[k];
      // Rays rejected by the angle test (NaN up among them) iterate on garbage but do not keep
      // the chunk iterating; they are reported as Parallel.
      pending = pending | ((c.angle_ok[k] != 0.0) & !(step_mm[k] < L.step_tol));
    }
    if (!pending) break;
  }
  const double ox = o.x(), oz = o.z();
  for (int k = 0; k < n; ++k) {
    const double den = dx[k] - a[k] * dz[k];
    const double t = (a[k] * oz - ox) / nonzero(den);
    const double Z = oz + t * dz[k];
    const double j = std::abs(dup_da[k]) * std::abs(l.qa[k]);  // |dup/dt| Z^2
    c.t[k] = t;
    c.z[k] = Z;
    c.dt_du[k] = Z * Z / (j + kTiny);
    c.converged[k] = step_mm[k] < L.step_tol;
  }
}

}  // namespace inspect3d::sl::detail
