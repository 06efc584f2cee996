#pragma once
// The value every registration returns: the transform and why it may not be trusted.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace inspect3d::reg {

/// Why a registration is (not) trustworthy. Anything but Ok must never be reported as a pass.
enum class RegistrationStatus {
  Ok,              ///< converged, enough overlap, low residual, well conditioned, unambiguous
  NotConverged,    ///< iteration limit reached before the convergence criteria held
  LowOverlap,      ///< fitness (overlap fraction) below the threshold
  HighResidual,    ///< inlier RMSE above the threshold
  IllConditioned,  ///< a direction of the 6-DoF pose is not constrained (plane, cylinder, ...)
  Ambiguous,       ///< a second, nearly as good hypothesis far from the best (symmetric part)
  Failed,          ///< no hypothesis at all (too few points, features or correspondences)
};

[[nodiscard]] const char* to_string(RegistrationStatus s);

struct RegistrationResult {
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();  ///< world frames, mm
  RegistrationStatus status = RegistrationStatus::Failed;
  std::string reason;      ///< one sentence for a user when status != Ok (numbers included)
  bool converged = false;  ///< the convergence criteria held (independent of the other checks)
  int iterations = 0;
  double fitness = 0.0;         ///< fraction of source points with a target match within range
  double inlier_rmse_mm = 0.0;  ///< RMS residual of the matched pairs
  size_t correspondences = 0;   ///< matched pairs at the last iteration
  /// Gauss-Newton information matrix J^T W J at the solution, parameters (rx, ry, rz, tx, ty, tz)
  /// of a left-multiplied increment about the source centroid, in rad and mm.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  /// The point (target frame, world mm) the information's rotation is about: the centroid of the
  /// matched source points after alignment. Pose graphs need it to use `information` correctly.
  Eigen::Vector3d information_centre = Eigen::Vector3d::Zero();
  /// Eigenvalues of the scale-normalized information (ascending) and min/max ratio; a ratio
  /// below the threshold means IllConditioned.
  Eigen::Matrix<double, 6, 1> information_eigenvalues = Eigen::Matrix<double, 6, 1>::Zero();
  double condition_ratio = 0.0;
  double seconds = 0.0;  ///< wall time of the call

  [[nodiscard]] bool trustworthy() const { return status == RegistrationStatus::Ok; }
};

}  // namespace inspect3d::reg
