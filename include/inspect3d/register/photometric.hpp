#pragma once
// Photometric refinement of a view-to-view pose: the printed texture itself, not keypoints.
//
// After ICP, a nearly symmetric turned part (an end cover) is held about its axis only by the
// texture pairs' anchors, and keypoints are good to ~0.05 deg there (SIFT localizes on pyramid
// levels, and its bias does not average out). Every textured pixel carries that information:
// this step aligns the source's texture to the target's image directly, pixel by pixel, with a
// projective point-to-plane term for the surface (direct RGB-D alignment as in
// Steinbruecker2011 and Kerl2013, with the geometric term beside it as in Park2017).
//
// The part turns under a light that stays with the scanner, so its shading changes from view to
// view while its print does not: both images are first normalized by their local mean and
// contrast (a (2r+1)^2 window), which removes smooth shading to first order.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/register/view.hpp"

namespace inspect3d::reg {

/// A view's texture, each value replaced by (value - local mean) / max(local contrast, floor)
/// over the valid pixels of a (2r+1)^2 window, with central-difference gradients.
struct NormalizedTexture {
  int width = 0, height = 0;
  std::vector<float> value, gx, gy;
  std::vector<std::uint8_t> ok;       ///< value defined (valid pixel, enough valid neighbours)
  std::vector<std::uint8_t> ok_grad;  ///< value and both gradients defined

  struct Sample {
    double value = 0.0, gx = 0.0, gy = 0.0;
  };
  /// Bilinear sample at pixel (u, v) (pixel centres at integers); nothing unless all four
  /// neighbours have a gradient.
  [[nodiscard]] std::optional<Sample> bilinear(double u, double v) const;
};

/// Normalizes the "texture" field of an organized cloud; pixels that are not valid or not finite
/// are left out of every window. `floor_fraction` times the median valid value is the contrast
/// floor. An empty result (width 0) when the cloud has no texture field.
[[nodiscard]] NormalizedTexture normalize_texture(const PointCloud& cloud, int radius,
                                                  double floor_fraction);

struct PhotometricParams {
  bool enabled = true;
  /// Local normalization window radius (px): (value - local mean) / local contrast. 4 px keeps
  /// a few speckles in the window while shading is nearly constant across it.
  int window_radius_px = 4;
  /// Local contrast floor, as a fraction of the image's median brightness: a flat, unprinted
  /// region stays near 0 instead of amplifying its noise.
  double contrast_floor = 0.02;
  /// Source points used (a regular subsample of the valid ones); 0 = all.
  size_t max_points = 50000;
  int max_iterations = 20;
  /// A source point whose target pixel lies farther off the target's surface than this (mm) is
  /// occluded there or seen on another surface: neither term uses it.
  double depth_gate_mm = 0.25;
  /// 1 sigma of the projective point-to-plane residual (mm): two scans of ~45 um noise.
  double depth_sigma_mm = 0.064;
  /// Normal stencil on the target grid (px either side) where the target has no normals.
  int normal_stencil_px = 2;
  /// Convergence: the last increment rotated by less than this and moved the centre by less.
  double rotation_tolerance_rad = 1e-5;
  double translation_tolerance_mm = 1e-4;
  /// The refined pose is kept only this close to the start (the ICP pose is good to ~0.1 deg):
  /// farther, the texture did not agree with the surface and the start is kept.
  double max_change_rad = 0.3 * 3.14159265358979323846 / 180.0;
  double max_change_mm = 0.1;
  /// Pixels per independent photometric observation: the texture term's weight is divided by
  /// it. The normalized texture's error is not only the camera's per-pixel noise: the shading
  /// that the normalization leaves (it removes it to first order) is shared by neighbouring
  /// pixels, and counting each pixel as independent lets it outvote the surface in directions
  /// the surface fixes well. experiment registration (seed 1, 200 trials each, docs/accuracy.md):
  /// 1 -> bunny 99 % success, 2 false trusts (0.054 deg), end cover 100 %, 0; 9 -> bunny 100 %,
  /// 0 (median 0.015 -> 0.010 deg), end cover 97 %, 6 (0.050-0.051 deg: there the texture must
  /// decide the turn about the axis, which the surface leaves nearly free). 1 is kept; the
  /// texture acting only along the directions the surface leaves weak would serve both.
  double pixels_per_observation = 1.0;
  /// Fewer photometric pairs than this: not enough printed surface in common.
  size_t min_pairs = 2000;
  /// A robust sigma of the normalized-texture residual above this means the two images do not
  /// show the same print (shading alone, as on an unprinted part, changes as the part turns):
  /// measured 0.27-0.28 on the speckled end cover's neighbouring views.
  double max_photometric_sigma = 0.5;
};

struct PhotometricResult {
  bool applied = false;  ///< the refined pose replaced the start
  std::string reason;    ///< why not, when not applied
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  /// Gauss-Newton information J^T W J of both terms at the solution: a left-multiplied increment
  /// (rx, ry, rz, tx, ty, tz) about `information_centre` (target frame), rad and mm, as
  /// RegistrationResult::information.
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d information_centre = Eigen::Vector3d::Zero();
  int iterations = 0;
  bool converged = false;
  size_t photometric_pairs = 0, geometric_pairs = 0;
  double photometric_sigma = 0.0;            ///< robust sigma of the normalized-texture residual
  double geometric_rms_mm = 0.0;             ///< RMS of the projective point-to-plane residual
  double change_rad = 0.0, change_mm = 0.0;  ///< refined against start (at the centre)
};

/// Refines `init` (target_from_source, world mm) with the texture of both views and the target's
/// surface. Needs two organized views with a "texture" field and the target's camera; otherwise,
/// or when too few pixels are shared, returns applied = false with the reason (never throws on
/// such views). `information_centre` is where the rotation is taken about (e.g. the ICP result's);
/// NaN = the centroid of the source's used points after `init`.
[[nodiscard]] PhotometricResult refine_photometric(
    const View& source, const View& target, const Eigen::Isometry3d& init,
    const PhotometricParams& params = {},
    const Eigen::Vector3d& information_centre = Eigen::Vector3d::Constant(NAN));

}  // namespace inspect3d::reg
