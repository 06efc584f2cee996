#pragma once
// Outlier removal by neighbourhood statistics (the filters of PCL and Open3D).
#include <cstdint>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud {

/// Statistical outlier removal as PCL's StatisticalOutlierRemoval: for every usable point the
/// mean distance d_i to its k nearest other points; with mu and sigma the mean and (sample)
/// standard deviation of all d_i, a point is kept when d_i <= mu + std_ratio * sigma.
struct StatisticalOutlierParams {
  int k = 20;              ///< neighbours per point, the point itself not counted (PCL's mean_k)
  double std_ratio = 2.0;  ///< sigma multiplier (PCL's stddev_mul_thresh); may be negative
};

/// Radius outlier removal: a point is kept when at least min_neighbors other usable points lie
/// within radius_mm of it (PCL's RadiusOutlierRemoval, Open3D's remove_radius_outlier).
struct RadiusOutlierParams {
  double radius_mm = 1.0;  ///< > 0
  int min_neighbors = 2;   ///< >= 1, the point itself not counted
};

struct OutlierResult {
  std::vector<std::uint32_t> kept;     ///< ascending input indices of the kept points
  std::vector<std::uint32_t> removed;  ///< ascending input indices of usable points removed
  PointCloud cloud;                    ///< the kept points (unorganized, same origin, attributes)
  /// statistical: per input point its mean neighbour distance d_i (NaN for unusable points);
  /// radius: the number of other points within radius_mm, counted up to min_neighbors + 1
  std::vector<float> score;
  double threshold = 0.0;  ///< statistical: mu + std_ratio * sigma (mm); radius: min_neighbors
};

/// Throws InputError on an empty cloud, arrays of mismatched size, non-finite params, k < 1.
/// Unusable (invalid or non-finite) points are neither kept nor counted as removed.
[[nodiscard]] OutlierResult statistical_outlier_removal(
    const PointCloud& cloud, const StatisticalOutlierParams& params = {});
[[nodiscard]] OutlierResult radius_outlier_removal(const PointCloud& cloud,
                                                   const RadiusOutlierParams& params = {});

}  // namespace inspect3d::cloud
