// Bad-input checks of ICP: every message names the field and the value.
#include <cmath>
#include <sstream>

#include "inspect3d/core/error.hpp"
#include "register/icp_internal.hpp"

namespace inspect3d::reg {
namespace {

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void require(bool ok, const std::string& field, double value, const char* what) {
  if (!ok) throw InputError("icp: IcpParams::" + field + " = " + num(value) + " " + what);
}

}  // namespace

const char* to_string(IcpMethod m) {
  switch (m) {
    case IcpMethod::PointToPoint:
      return "point_to_point";
    case IcpMethod::PointToPlane:
      return "point_to_plane";
    case IcpMethod::Gicp:
      return "gicp";
  }
  return "unknown";
}

const char* to_string(RobustKernel k) {
  switch (k) {
    case RobustKernel::None:
      return "none";
    case RobustKernel::Huber:
      return "huber";
    case RobustKernel::Tukey:
      return "tukey";
    case RobustKernel::Cauchy:
      return "cauchy";
  }
  return "unknown";
}

void check_params(const IcpParams& p) {
  const auto& sched = p.max_distance_schedule_mm;
  if (sched.empty()) throw InputError("icp: IcpParams::max_distance_schedule_mm is empty");
  for (size_t i = 0; i < sched.size(); ++i) {
    require(std::isfinite(sched[i]) && sched[i] > 0,
            "max_distance_schedule_mm[" + std::to_string(i) + "]", sched[i],
            "must be finite and > 0");
  }
  require(p.max_iterations >= 1, "max_iterations", p.max_iterations, "must be >= 1");
  require(std::isfinite(p.kernel_scale_mm) && p.kernel_scale_mm >= 0, "kernel_scale_mm",
          p.kernel_scale_mm, "must be finite and >= 0 (0 = automatic)");
  require(std::isfinite(p.translation_tolerance_mm) && p.translation_tolerance_mm >= 0,
          "translation_tolerance_mm", p.translation_tolerance_mm, "must be finite and >= 0");
  require(std::isfinite(p.rotation_tolerance_rad) && p.rotation_tolerance_rad >= 0,
          "rotation_tolerance_rad", p.rotation_tolerance_rad, "must be finite and >= 0");
  require(std::isfinite(p.coarse_tolerance_factor) && p.coarse_tolerance_factor >= 1,
          "coarse_tolerance_factor", p.coarse_tolerance_factor, "must be finite and >= 1");
  require(std::isfinite(p.min_fitness) && p.min_fitness >= 0 && p.min_fitness <= 1, "min_fitness",
          p.min_fitness, "must be in [0, 1]");
  require(std::isfinite(p.max_rmse_mm) && p.max_rmse_mm >= 0, "max_rmse_mm", p.max_rmse_mm,
          "must be finite and >= 0");
  require(std::isfinite(p.min_condition_ratio) && p.min_condition_ratio >= 0 &&
              p.min_condition_ratio <= 1,
          "min_condition_ratio", p.min_condition_ratio, "must be in [0, 1]");
  require(std::isfinite(p.gicp_epsilon) && p.gicp_epsilon > 0 && p.gicp_epsilon <= 1,
          "gicp_epsilon", p.gicp_epsilon, "must be in (0, 1]");
  require(p.normal_neighbours >= 3, "normal_neighbours", p.normal_neighbours, "must be >= 3");
}

void check_init(const Eigen::Isometry3d& init) {
  if (!init.matrix().allFinite()) {
    throw InputError("icp: init_target_from_source is not finite");
  }
  const Eigen::Matrix3d R = init.linear();
  const double err = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (err > 1e-6 || R.determinant() < 0) {
    throw InputError("icp: init_target_from_source rotation is not a rotation (|R^T R - I| = " +
                     num(err) + ", det = " + num(R.determinant()) + ")");
  }
}

std::vector<size_t> usable_indices(const PointCloud& cloud, const char* which) {
  const std::string name = std::string("icp: ") + which + " cloud";
  if (!cloud.origin.allFinite()) throw InputError(name + ": origin is not finite");
  if (cloud.empty()) throw InputError(name + " is empty");
  if (!cloud.valid.empty() && cloud.valid.size() != cloud.size()) {
    throw InputError(name + ": valid has " + std::to_string(cloud.valid.size()) + " entries for " +
                     std::to_string(cloud.size()) + " points");
  }
  std::vector<size_t> idx;
  idx.reserve(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.is_valid(i) && cloud.positions[i].allFinite()) idx.push_back(i);
  }
  if (idx.empty()) {
    throw InputError(name + " has no usable point (all " + std::to_string(cloud.size()) +
                     " are invalid or NaN)");
  }
  if (idx.size() < 2) throw InputError(name + " has only one usable point (need >= 2)");
  if (extent_of(cloud, idx) == 0.0) {
    throw InputError(name + ": all " + std::to_string(idx.size()) + " usable points coincide");
  }
  return idx;
}

double extent_of(const PointCloud& cloud, const std::vector<size_t>& indices) {
  Eigen::AlignedBox3d box;
  for (size_t i : indices) box.extend(cloud.positions[i].cast<double>());
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

void check_units(double source_extent_mm, double target_extent_mm) {
  const double ratio =
      std::max(source_extent_mm, target_extent_mm) / std::min(source_extent_mm, target_extent_mm);
  if (ratio > 100.0) {
    throw InputError("icp: source extent " + num(source_extent_mm) + " mm and target extent " +
                     num(target_extent_mm) + " mm differ by " + num(ratio) +
                     "x (> 100x): are both clouds in mm? (one may be in metres)");
  }
}

}  // namespace inspect3d::reg
