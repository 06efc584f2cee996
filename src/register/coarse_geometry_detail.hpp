#pragma once
// Private stages of coarse_from_geometry, split out so each file stays short.
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/register/coarse_geometry.hpp"
#include "inspect3d/register/fpfh.hpp"

namespace inspect3d::reg::detail {

using Samples = GeometryFeatures;

/// Fills centre, points and normals (voxel centroids centred on their mean, sorted by voxel key:
/// deterministic). Throws InputError for an empty cloud, missing normals or NaN positions.
Samples voxel_samples(const PointCloud& cloud, float voxel_mm, const char* which);

struct Correspondence {
  std::uint32_t source = 0, target = 0;
};

/// Exact nearest neighbours in FPFH space (L2, brute force by blocks) among the `max_points`
/// most distinctive descriptors of each side (0 = all), mutual if asked.
std::vector<Correspondence> match_descriptors(const std::vector<FpfhDescriptor>& source,
                                              const std::vector<FpfhDescriptor>& target,
                                              bool mutual, int max_points);

struct Hypothesis {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  ///< target_from_source, local frames
  int support = 0;    ///< correspondences within the inlier distance
  int iteration = 0;  ///< RANSAC draw that produced it (tie-break: deterministic order)
};

/// RANSAC over 3-point samples; returns up to params.hypotheses distinct best hypotheses (by
/// support), best first. `iterations` gets the number of draws.
std::vector<Hypothesis> ransac_hypotheses(const Samples& source, const Samples& target,
                                          const std::vector<Correspondence>& corr,
                                          const GeometryCoarseParams& params, int& iterations);

/// Poses differ by more than the ambiguity thresholds (rotation, or motion of the source centre).
bool poses_differ(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                  const GeometryCoarseParams& params);

}  // namespace inspect3d::reg::detail
