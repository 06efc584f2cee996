#pragma once
// Fast Point Feature Histograms (Rusu, Blodow, Beetz, ICRA 2009): a rotation-invariant description
// of the surface around a point from the angles between its normal and its neighbours' normals.
// The geometry-only coarse registration matches these between two clouds.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::reg {

/// 3 angular features x 11 bins (Rusu 2009 Sec. IV: the 33-bin FPFH of PCL and Open3D).
using FpfhDescriptor = std::array<float, 33>;

struct FpfhParams {
  float radius_mm = 0.0f;   ///< neighbourhood radius; required > 0 (~5 voxels is typical)
  int max_neighbors = 100;  ///< nearest ones kept inside the radius (bounds the cost per point)
};

/// FPFH of every point. `points` and `normals` (unit, finite) are parallel arrays. Points without
/// neighbours get an all-zero descriptor. oneTBB parallel, deterministic.
[[nodiscard]] std::vector<FpfhDescriptor> compute_fpfh(std::span<const Eigen::Vector3f> points,
                                                       std::span<const Eigen::Vector3f> normals,
                                                       const FpfhParams& params);

/// Convenience for a whole cloud: every point must be valid with a finite position and normal.
/// Throws InputError for an empty cloud, missing or non-finite normals or positions, radius <= 0.
[[nodiscard]] std::vector<FpfhDescriptor> compute_fpfh(const PointCloud& cloud,
                                                       const FpfhParams& params);

/// The four pair features (phi, alpha, theta, d) of Rusu 2009 eq. (1)-(2) for two oriented points,
/// as Open3D/PCL compute them: returned as (theta, alpha, phi, d) with theta in [-pi, pi]
/// (a polynomial atan2, |error| < 2.1e-4 rad: 1/2700 of a 0.57 rad bin).
[[nodiscard]] Eigen::Vector4f pair_features(const Eigen::Vector3f& p1, const Eigen::Vector3f& n1,
                                            const Eigen::Vector3f& p2, const Eigen::Vector3f& n2);

}  // namespace inspect3d::reg
