#pragma once
// The camera-projector ray solver, working on batches of rays that share the camera centre.
// Method and formulas: include/inspect3d/sl/triangulation.hpp. Rays are solved a batch at a time
// with branch-free loops over the batch, so the compiler vectorizes them and the long
// division/Newton latency chains of different pixels overlap (a pixel-at-a-time loop was ~5x
// slower on the Gauss-Newton path; bench/triangulate_bench.cpp).
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>

#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::sl::detail {

/// Projector intrinsics unpacked into scalars for the hot loop.
struct ProjectorIntrinsics {
  double fx, fy, skew, cx, cy;
  double k1, k2, p1, p2, k3;
  bool distorted;
  explicit ProjectorIntrinsics(const PinholeModel& m)
      : fx(m.K(0, 0)),
        fy(m.K(1, 1)),
        skew(m.K(0, 1)),
        cx(m.K(0, 2)),
        cy(m.K(1, 2)),
        k1(m.distortion[0]),
        k2(m.distortion[1]),
        p1(m.distortion[2]),
        p2(m.distortion[3]),
        k3(m.distortion[4]),
        distorted(m.has_distortion()) {}
};

/// Solver settings derived once from TriangulationParams.
struct SolverLimits {
  double sin2_min_angle, min_range, max_range, max_sigma, step_tol;
  int max_iterations;
  explicit SolverLimits(const TriangulationParams& p)
      : sin2_min_angle(std::sin(p.min_ray_plane_angle_rad) * std::sin(p.min_ray_plane_angle_rad)),
        min_range(p.min_range_mm),
        max_range(p.max_range_mm),
        max_sigma(p.max_uncertainty_mm > 0 ? p.max_uncertainty_mm
                                           : std::numeric_limits<double>::infinity()),
        step_tol(p.step_tolerance_mm),
        max_iterations(p.max_iterations) {}
};

/// Least-squares weight 1/sigma^2 of an observation. A non-finite sigma weighs 1 (the point stays
/// usable; its uncertainty is reported as NaN), a zero sigma is clamped so the weight is finite.
inline double weight_of(double sigma) {
  if (!std::isfinite(sigma)) return 1.0;
  const double s = std::max(std::abs(sigma), 1e-12);
  return 1.0 / (s * s);
}

inline constexpr int kBatch = 64;

/// Up to kBatch rays from one camera centre. Inputs: dx..wv (an unused axis has weight 0 and
/// coordinate 0); `unknown_sigma` marks rays whose uncertainty must be reported as NaN.
/// Outputs: t, sigma_t, reject, iterations (of the batch).
struct RayBatch {
  int n = 0;
  double dx[kBatch], dy[kBatch], dz[kBatch];  ///< unit directions, projector frame
  double up[kBatch], vp[kBatch];
  double wu[kBatch], wv[kBatch];
  bool unknown_sigma[kBatch];
  size_t index[kBatch];  ///< caller's bookkeeping (pixel index)
  double t[kBatch], sigma_t[kBatch];
  RayReject reject[kBatch];
  int iterations = 0;

  /// Appends one ray; false when the observation has no usable axis.
  bool push(const Eigen::Vector3d& dir, const ProjectorObservation& obs, size_t idx) {
    const bool use_u = std::isfinite(obs.up), use_v = std::isfinite(obs.vp);
    if (!use_u && !use_v) return false;
    dx[n] = dir.x();
    dy[n] = dir.y();
    dz[n] = dir.z();
    up[n] = use_u ? obs.up : 0.0;
    vp[n] = use_v ? obs.vp : 0.0;
    wu[n] = use_u ? weight_of(obs.sigma_up) : 0.0;
    wv[n] = use_v ? weight_of(obs.sigma_vp) : 0.0;
    unknown_sigma[n] =
        (use_u && !std::isfinite(obs.sigma_up)) || (use_v && !std::isfinite(obs.sigma_vp));
    index[n] = idx;
    ++n;
    return true;
  }
};

/// Up-only rays of one row segment (the map loop's fast path, triangulation.cpp): t, z = the
/// point's depth in the projector frame, dt_du = |dt / d up| (so sigma_t = sigma_up dt_du),
/// angle_ok / converged = 1 or 0 (doubles, so that a loop over the chunk has one vector width).
struct UpChunk {
  static constexpr int kSize = 256;
  double t[kSize], z[kSize], dt_du[kSize], angle_ok[kSize], converged[kSize];
};

/// Moves the chunk's rays from their distortion-free start (t of the plane n_up . X = 0) to the
/// root of p_up(X(t)) = up through the projector's distortion (triangulation_up_newton.cpp).
/// dx/dy/dz: unit ray directions in the projector frame; up: the observations.
void refine_up_distorted(const Eigen::Vector3d& o, const ProjectorIntrinsics& P,
                         const SolverLimits& L, int n, const double* dx, const double* dy,
                         const double* dz, const float* up, UpChunk& c);

/// Solves every ray of the batch from camera centre `o` (projector frame).
void solve_batch(const Eigen::Vector3d& o, const ProjectorIntrinsics& P, const SolverLimits& L,
                 RayBatch& b);

}  // namespace inspect3d::sl::detail
