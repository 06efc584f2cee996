// The ICP loop: a schedule of correspondence distances, Gauss-Newton steps, then an assessment.
#include "inspect3d/register/icp.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>

#include "inspect3d/core/error.hpp"
#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

// Centred frame: x_c = x_world - c. T_c = Tr(-c) T Tr(c), so t_c = R c + t - c.
Eigen::Isometry3d to_centred(const Eigen::Isometry3d& T, const Eigen::Vector3d& c) {
  Eigen::Isometry3d out = T;
  out.translation() = T.linear() * c + T.translation() - c;
  return out;
}

Eigen::Isometry3d to_world(const Eigen::Isometry3d& Tc, const Eigen::Vector3d& c) {
  Eigen::Isometry3d out = Tc;
  out.translation() = Tc.translation() + c - Tc.linear() * c;
  return out;
}

// RMS radius of the matched points about their centroid: the lever arm that makes a rotation
// comparable to a translation (rotation w moves points by about L |w|).
double lever_arm(const IcpSums& s) {
  const double n = static_cast<double>(s.matched);
  const Eigen::Vector3d m = s.sum_y / n;
  return std::sqrt(std::max(s.sum_y_sq / n - m.squaredNorm(), 1e-12));
}

// Gauss-Newton step H d = -b, solved in the scaled parameters (L w, t) by eigen-decomposition
// with the unobservable directions (eigenvalue < 1e-9 of the largest) left out, so a plane or
// cylinder does not slide off along noise; its status reports the degeneracy.
Vector6d solve_step(const IcpSums& s) {
  const double L = lever_arm(s);
  Matrix6d S = Matrix6d::Identity();
  S.diagonal().head<3>().setConstant(1.0 / L);
  const Matrix6d Hs = S * s.H * S;
  const Vector6d bs = S * s.b;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(Hs);
  const Vector6d& lambda = es.eigenvalues();
  Vector6d ds = Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (lambda(i) <= 1e-9 * lambda(5) || lambda(i) <= 0) continue;
    const Vector6d v = es.eigenvectors().col(i);
    ds -= v * (v.dot(bs) / lambda(i));
  }
  return S * ds;
}

// The schedule's gates are ~3 sigma of the expected residual, so sigma ~ gate / 3, times each
// kernel's 95 %-efficiency constant for Gaussian noise (Zhang 1997, Table 1; Huber 1.345,
// Tukey 4.685, Cauchy 2.385).
double auto_kernel_scale(const IcpParams& p, double max_distance) {
  const double sigma = max_distance / 3.0;
  switch (p.kernel) {
    case RobustKernel::Huber:
      return 1.345 * sigma;
    case RobustKernel::Tukey:
      return 4.685 * sigma;
    case RobustKernel::Cauchy:
      return 2.385 * sigma;
    case RobustKernel::None:
      break;
  }
  return sigma;
}

PassSettings pass_settings(const IcpParams& p, double max_distance) {
  PassSettings s;
  s.method = p.method;
  s.kernel = p.kernel;
  s.kernel_scale_mm =
      p.kernel_scale_mm > 0 ? p.kernel_scale_mm : auto_kernel_scale(p, max_distance);
  s.max_distance_mm = max_distance;
  s.gicp_epsilon = p.gicp_epsilon;
  return s;
}

struct LoopState {
  Eigen::Isometry3d T;                 ///< centred target_from_source
  std::vector<std::uint32_t> matches;  ///< last target match per source point
  int iterations = 0;
  bool converged = false;
  bool lost = false;                            ///< too few correspondences at some stage
  std::vector<Eigen::Isometry3d> recent_poses;  ///< cycle detection (settled_in_cycle)
  std::vector<std::pair<double, double>> recent_steps;
};

// Nearest-neighbour correspondences are discrete: on a subsampled source the iteration can end
// in a short cycle, hopping between a few assignments forever with steps just above the
// tolerance. When the pose comes back within tolerance to one of the last 4 poses and no step
// of the cycle moves the points by more than 10x the translation tolerance (rotation counted as
// the displacement it causes at the RMS radius), the answer is settled to that precision.
bool settled_in_cycle(LoopState& st, const Eigen::Vector3d& m, double moved,
                      double rotation_displacement, double tol_t) {
  st.recent_steps.push_back({moved, rotation_displacement});
  st.recent_poses.push_back(st.T);
  if (st.recent_poses.size() > 5) {
    st.recent_poses.erase(st.recent_poses.begin());
    st.recent_steps.erase(st.recent_steps.begin());
  }
  if (st.recent_poses.size() < 3) return false;
  for (const auto& [t, r] : st.recent_steps)
    if (t > 10.0 * tol_t || r > 10.0 * tol_t) return false;
  for (size_t k = 0; k + 2 < st.recent_poses.size(); ++k) {
    const Eigen::Isometry3d D = st.T * st.recent_poses[k].inverse();
    if ((D * m - m).norm() < tol_t) return true;
  }
  return false;
}

// Runs one stage of the schedule; true when its convergence test held.
struct CentredAnchors {
  std::vector<Eigen::Vector3d> source, target;
  double weight = 0.0;
};

bool run_stage(const IcpTarget::Data& tgt, const IcpSource& src, const IcpParams& p, size_t stage,
               const CentredAnchors& anchors, LoopState& st) {
  const size_t stages = p.max_distance_schedule_mm.size();
  const bool last = stage + 1 == stages;
  const int cap = last ? p.max_iterations - st.iterations
                       : std::max(1, p.max_iterations / static_cast<int>(stages));
  const double factor = last ? 1.0 : p.coarse_tolerance_factor;
  PassSettings s = pass_settings(p, p.max_distance_schedule_mm[stage]);
  for (int it = 0; it < cap && st.iterations < p.max_iterations; ++it) {
    // Walk from the previous matches once the pose is close: after the first stage's first
    // pass (the kd-tree gives every start point exactly).
    s.walk = p.graph_correspondences && (stage > 0 || it > 0);
    IcpSums sums = linearize(tgt, src, st.T, s, st.matches);
    if (sums.matched < std::max<size_t>(p.min_correspondences, 6)) {
      st.lost = true;
      return false;
    }
    add_anchors(sums, anchors.source, anchors.target, st.T, anchors.weight);
    const Vector6d d = solve_step(sums);
    st.T = increment(d) * st.T;
    ++st.iterations;
    // Motion of the matched source centroid m: R(w) m + t - m ~ w x m + t.
    const Eigen::Vector3d m = sums.sum_y / static_cast<double>(sums.matched);
    const double moved = (d.head<3>().cross(m) + d.tail<3>()).norm();
    const double tol_t = factor * p.translation_tolerance_mm;
    const double tol_r = factor * p.rotation_tolerance_rad;
    if (moved < tol_t && d.head<3>().norm() < tol_r) return true;
    // In a cycle the rotation hops are judged by the displacement they cause at the points'
    // RMS radius: 3e-6 rad on a 20 mm part is 0.06 um, far below the translation tolerance.
    const double rms_radius = std::sqrt(
        std::max(0.0, sums.sum_y_sq / static_cast<double>(sums.matched) - m.squaredNorm()));
    if (settled_in_cycle(st, m, moved, d.head<3>().norm() * rms_radius, tol_t)) return true;
  }
  return false;
}

CentredAnchors centred_anchors(const IcpAnchors& a, const Eigen::Vector3d& c) {
  if (a.source.size() != a.target.size())
    throw InputError("icp: anchor source and target counts differ");
  if (!(std::isfinite(a.weight) && a.weight >= 0))
    throw InputError("icp: anchor weight must be finite and >= 0");
  CentredAnchors out;
  out.weight = a.weight;
  for (size_t i = 0; i < a.source.size(); ++i) {
    if (!a.source[i].allFinite() || !a.target[i].allFinite())
      throw InputError("icp: anchor pair " + std::to_string(i) + " is not finite");
    out.source.push_back(a.source[i] - c);
    out.target.push_back(a.target[i] - c);
  }
  return out;
}

}  // namespace

RegistrationResult icp(const PointCloud& source, const IcpTarget& target,
                       const Eigen::Isometry3d& init_target_from_source, const IcpParams& p) {
  return icp(source, target, init_target_from_source, p, IcpAnchors{});
}

RegistrationResult icp(const PointCloud& source, const IcpTarget& target,
                       const Eigen::Isometry3d& init_target_from_source, const IcpParams& p,
                       const IcpAnchors& anchor_pairs) {
  const auto start = std::chrono::steady_clock::now();
  check_params(p);
  check_init(init_target_from_source);
  const IcpTarget::Data& tgt = target.data();
  const CentredAnchors anchors = centred_anchors(anchor_pairs, tgt.centre);
  const IcpSource src = prepare_source(source, tgt.centre, p);
  check_units(src.extent_mm, tgt.extent_mm);

  LoopState st;
  st.T = to_centred(init_target_from_source, tgt.centre);
  st.matches.assign(src.points.size(), kNoMatch);
  const size_t stages = p.max_distance_schedule_mm.size();
  for (size_t stage = 0; stage < stages && !st.lost; ++stage) {
    const bool ok = run_stage(tgt, src, p, stage, anchors, st);
    if (stage + 1 == stages) st.converged = ok;
  }

  RegistrationResult r;
  r.target_from_source = to_world(st.T, tgt.centre);
  r.converged = st.converged && !st.lost;
  r.iterations = st.iterations;
  PassSettings final_pass = pass_settings(p, p.max_distance_schedule_mm.back());
  final_pass.with_plane_information = true;
  // The assessment pass searches the kd-tree even when iterating walked: a walk can stop at a
  // point a little farther than the nearest, which would understate the fitness.
  final_pass.walk = false;
  IcpSums final_sums = linearize(tgt, src, st.T, final_pass, st.matches);
  add_anchors(final_sums, anchors.source, anchors.target, st.T, anchors.weight);
  assess(final_sums, src.points.size(), p, r);
  r.information_centre += tgt.centre;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

RegistrationResult icp(const PointCloud& source, const PointCloud& target,
                       const Eigen::Isometry3d& init_target_from_source, const IcpParams& p) {
  check_params(p);  // before the (possibly long) target preparation
  check_init(init_target_from_source);
  (void)usable_indices(source, "source");  // a bad source is named before the target is prepared
  return icp(source, IcpTarget(target, p.normal_neighbours, p.graph_correspondences),
             init_target_from_source, p);
}

}  // namespace inspect3d::reg
