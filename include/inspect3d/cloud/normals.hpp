#pragma once
// Surface normals by PCA of each point's neighbourhood (the eigenvector of the smallest
// eigenvalue of the neighbourhood covariance), with a fast path on organized camera grids that
// takes the neighbours from a pixel window instead of a kd-tree.
//
// Precision: every neighbourhood is centred on its own query point (in double) before the
// covariance is accumulated, so a cloud far from the world origin (see PointCloud::origin) or
// with large float offsets gives the same normals as one at the origin.
#include <Eigen/Core>
#include <vector>

#include "inspect3d/cloud/kdtree.hpp"
#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud {

struct NormalParams {
  int k = 16;              ///< neighbours for PCA on unorganized clouds
  float radius_mm = 0.0f;  ///< > 0: only neighbours within this radius (and at most k)
  int grid_radius = 2;     ///< organized fast path: (2r+1)^2 window on the camera grid
  /// organized: skip window points farther than this from the centre (0 = 3x median spacing,
  /// automatic). Applied per ring: a window point r pixels away (Chebyshev) is kept when it lies
  /// within r * max_depth_jump_mm of the centre; the median spacing is that of horizontally
  /// adjacent valid pixels.
  float max_depth_jump_mm = 0.0f;
  bool use_grid = true;  ///< use the organized fast path when the cloud is organized
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();  ///< world mm; normals point towards it
  /// Organized clouds whose camera is not known (a PLY or PCD grid): orient each normal by the
  /// grid's handedness instead of the viewpoint. In an OpenCV camera's image (x right, y down)
  /// dP/du x dP/dv points away from the camera at every visible point, wherever the camera is;
  /// a viewpoint guessed at the origin flips every normal whose tangent plane passes between the
  /// origin and the camera. Falls back to the viewpoint where the window is degenerate.
  bool orient_by_grid = false;
};

/// Fills cloud.normals (unit) by PCA of each point's neighbourhood, oriented towards the viewpoint.
/// Points with < 3 usable neighbours or invalid get NaN normals. Also adds scalar field "curvature"
/// (lambda0/sum).
void estimate_normals(PointCloud& cloud, const NormalParams& params = {});

/// Per-point 3x3 covariance of the k-neighbourhood (for GICP); invalid -> NaN matrix.
std::vector<Eigen::Matrix3d> neighbourhood_covariances(const PointCloud& cloud, const KdTree& tree,
                                                       int k);

}  // namespace inspect3d::cloud
