// Why an ICP result may not be trusted: overlap, residual, conditioning, convergence.
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

// Maps an increment about the point m (w, t_m) to the increment about the centre (w, t_c):
// R(w)(y - m) + m + t_m = R(w) y + t_m + (I - R(w)) m, and to first order (I - R(w)) m = m x w,
// so t_c = t_m + [m]x w.
Matrix6d about_point(const Eigen::Vector3d& m) {
  Matrix6d A = Matrix6d::Identity();
  A.block<3, 3>(3, 0) = skew(m);
  return A;
}

struct Conditioning {
  Vector6d eigenvalues = Vector6d::Zero();
  double ratio = 0.0;
};

// Gelfand et al. 2003 ("Geometrically stable sampling for the ICP algorithm", Sec. 3): the
// point-to-plane information shows which motions leave every point on its tangent plane. The
// rotation parameters are scaled by the RMS radius L of the matched points (w_s = L w moves the
// points by about |w_s| mm), so rotational and translational eigenvalues are comparable. We use
// the point-to-plane form for every method: point-to-point's own J^T J is full rank on a plane,
// yet its correspondences slide.
Conditioning conditioning(const Matrix6d& plane_info_about_m, double L) {
  Matrix6d S = Matrix6d::Identity();
  S.diagonal().head<3>().setConstant(1.0 / L);
  const Matrix6d scaled = S * plane_info_about_m * S;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(scaled, Eigen::EigenvaluesOnly);
  Conditioning c;
  c.eigenvalues = es.eigenvalues();  // ascending
  const double top = c.eigenvalues(5);
  c.ratio = top > 0 ? std::max(0.0, c.eigenvalues(0)) / top : 0.0;
  return c;
}

std::string reason_for(const RegistrationResult& r, const IcpParams& p, size_t source_points) {
  std::ostringstream s;
  switch (r.status) {
    case RegistrationStatus::Failed:
      s << "only " << r.correspondences << " of " << source_points
        << " source points have a target point within " << p.max_distance_schedule_mm.back()
        << " mm (need " << p.min_correspondences << ")";
      break;
    case RegistrationStatus::LowOverlap:
      s << "overlap " << r.fitness << " below " << p.min_fitness << " (" << r.correspondences
        << " of " << source_points << " source points matched within "
        << p.max_distance_schedule_mm.back() << " mm)";
      break;
    case RegistrationStatus::IllConditioned:
      s << "pose not constrained in every direction: eigenvalue ratio " << r.condition_ratio
        << " below " << p.min_condition_ratio
        << " (the surface can slide or turn in itself: plane, cylinder, sphere, ...)";
      break;
    case RegistrationStatus::HighResidual:
      s << "inlier RMSE " << r.inlier_rmse_mm << " mm above " << p.max_rmse_mm << " mm";
      break;
    case RegistrationStatus::NotConverged:
      s << "not converged after " << r.iterations << " iterations (tolerances "
        << p.translation_tolerance_mm << " mm, " << p.rotation_tolerance_rad << " rad)";
      break;
    default:
      break;
  }
  return s.str();
}

}  // namespace

void assess(const IcpSums& pass, size_t source_points, const IcpParams& p, RegistrationResult& r) {
  r.correspondences = pass.matched;
  r.fitness = source_points ? static_cast<double>(pass.matched) / source_points : 0.0;
  if (pass.matched > 0) {
    const double n = static_cast<double>(pass.matched);
    r.inlier_rmse_mm = std::sqrt(pass.sum_e_sq / n);
    const Eigen::Vector3d m = pass.sum_y / n;
    const double L = std::sqrt(std::max(pass.sum_y_sq / n - m.squaredNorm(), 1e-300));
    const Matrix6d A = about_point(m);
    r.information = A.transpose() * pass.H * A;
    r.information_centre = m;  // centred frame; icp() adds the target centre
    const Conditioning c = conditioning(A.transpose() * pass.H_plane * A, L);
    r.information_eigenvalues = c.eigenvalues;
    r.condition_ratio = c.ratio;
  }
  if (pass.matched < std::max<size_t>(p.min_correspondences, 6)) {
    r.status = RegistrationStatus::Failed;
  } else if (r.fitness < p.min_fitness) {
    r.status = RegistrationStatus::LowOverlap;
  } else if (r.condition_ratio < p.min_condition_ratio) {
    r.status = RegistrationStatus::IllConditioned;
  } else if (r.inlier_rmse_mm > p.max_rmse_mm) {
    r.status = RegistrationStatus::HighResidual;
  } else if (!r.converged) {
    r.status = RegistrationStatus::NotConverged;
  } else {
    r.status = RegistrationStatus::Ok;
  }
  r.reason = reason_for(r, p, source_points);
}

}  // namespace inspect3d::reg
