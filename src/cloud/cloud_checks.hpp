#pragma once
// Input checks and small helpers shared by the cloud module's algorithms (private header).
#include <cmath>
#include <string>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud::detail {

/// Throws InputError naming `where` when the cloud is empty or its arrays disagree in size
/// (positions vs width*height, valid, normals, colours, scalar fields).
void check_cloud(const PointCloud& cloud, const std::string& where);

/// Throws InputError "where: field = value (must be ...)" unless `value` is finite and >= `min`.
void check_param(const std::string& where, const std::string& field, double value, double min);

/// Valid flag set and every coordinate finite.
[[nodiscard]] inline bool usable(const PointCloud& cloud, size_t i) {
  return cloud.is_valid(i) && cloud.positions[i].allFinite();
}

/// Number of usable points.
[[nodiscard]] size_t count_usable(const PointCloud& cloud);

/// Mean of the usable positions in double (relative to cloud.origin); zero when there are none.
[[nodiscard]] Eigen::Vector3d mean_position(const PointCloud& cloud);

}  // namespace inspect3d::cloud::detail
