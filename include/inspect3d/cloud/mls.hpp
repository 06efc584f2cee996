#pragma once
// Moving least squares (MLS) smoothing and up-sampling, as PCL's MovingLeastSquares.
//
// For each usable point q (Alexa et al. 2003; PCL's implementation):
//  1. neighbours within radius_mm, Gaussian weights w = exp(-d^2 / gauss_mm^2);
//  2. a weighted PCA plane through their weighted mean gives the normal n and, projecting q on
//     it, the local frame (origin o, axes u, v, n);
//  3. kQuadratic: a weighted least-squares height field h(x, y) = c0 + c1 x + c2 y + c3 x^2 +
//     c4 x y + c5 y^2 over the neighbours' local coordinates (x, y, h);
//  4. the smoothed point is o + h(0, 0) n (kPlane: o), its normal that of the fitted surface.
// Up-sampling (PCL's SAMPLE_LOCAL_PLANE): instead of one point per input point, the fit is
// sampled on a square grid of step upsampling_step_mm over the disk of radius
// upsampling_radius_mm around (0, 0) of each point's local frame; (0, 0) is always a sample.
// Everything is centred on q in double, so clouds far from the origin give the same result.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"

namespace inspect3d::cloud {

enum class MlsFit { kPlane, kQuadratic };

struct MlsParams {
  double radius_mm = 2.0;  ///< neighbourhood radius, > 0; a few times the point spacing
  double gauss_mm = 0.0;   ///< Gaussian weight width; 0 = radius_mm (PCL's default)
  MlsFit fit = MlsFit::kQuadratic;
  /// Fewer usable neighbours (the point included) than this: the point is copied unchanged
  /// with a NaN normal and counted in MlsResult::unfitted. 0 = 3 for kPlane, 6 for kQuadratic.
  int min_neighbors = 0;
  double upsampling_radius_mm = 0.0;  ///< > 0: up-sample (see the file comment)
  double upsampling_step_mm = 0.0;    ///< grid step of the up-sampling, > 0 when up-sampling
  /// Normals are oriented like the input normals when the cloud has them, else towards this
  /// point (world mm).
  Eigen::Vector3d viewpoint = Eigen::Vector3d::Zero();
};

struct MlsResult {
  PointCloud cloud;  ///< unorganized, same origin; normals of the fit; colours/scalars of source
  std::vector<std::uint32_t> source;  ///< per output point: the input point it came from
  size_t unfitted = 0;                ///< usable input points without enough neighbours
};

/// Throws InputError on an empty cloud, arrays of mismatched size, non-finite or out-of-range
/// params, or an up-sampling grid of more than 10000 samples per point.
[[nodiscard]] MlsResult mls_smooth(const PointCloud& cloud, const MlsParams& params = {});

}  // namespace inspect3d::cloud
