#pragma once
// Camera-camera reconstruction through decoded projector codes: when the projector is not
// calibrated, it still labels the surface. Pixels of cameras A and B that decode to the same
// projector coordinate (up, vp) see the same surface point, so they are a stereo match; the
// calibrated cameras triangulate it (sl/triangulation.hpp, triangulate_stereo: midpoint method).
//
//   const CodeMatchResult m = match_codes(map_a, map_b, cam_a, cam_b, {});
//   const PointCloud cloud = code_match_cloud(m);   // one point per matched projector cell
//
// Matching (per projector cell, not per pixel): both cameras' valid pixels are bucketed by the
// projector cell  (floor((up + 0.5) / cell_px), floor((vp + 0.5) / cell_px))  they decode to, and
// each cell seen by both cameras gives ONE match: the centroid of A's pixels in the cell against
// the centroid of B's. Why per cell: a binary (Gray) code says only which cell a pixel sees, not
// where inside it. Pairing each A pixel centre with B's centroid would put A's side anywhere in
// the cell's footprint (an error uniform over the footprint, sigma = footprint / sqrt(12) per
// axis, i.e. ~0.3-0.6 camera px for 1-2 px footprints), and the per-pixel points of one cell
// would be neither independent nor more accurate. Both centroids estimate the image of the same
// cell centre (the local projector->image map is affine to first order), so their error only
// comes from the discrete pixel sampling of the cell's boundary and shrinks with the pixel
// count. Per-pixel matching pays off for continuous (phase) codes, where (up, vp) could be
// interpolated in B at sub-cell precision; it is not implemented (phase maps are bucketed too).
//
// Check: a true match lies on its epipolar line. The residual is the distance (px, undistorted
// pixels of camera B) of B's centroid from the epipolar line of A's centroid, with the essential
// matrix E = [t]x R of b_from_a (Hartley & Zisserman, 2nd ed., sec. 9.6) and F = K_b^-T E K_a^-1
// (sec. 9.2.2). Matches above max_epipolar_px are rejected; a pair whose inlier fraction is
// below min_inlier_fraction is reported as failed (status): its calibration does not fit the
// codes (e.g. swapped cameras), and the few matches that pass by chance have wrong depths.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "inspect3d/core/camera.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/sl/projector_map.hpp"
#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::sl {

struct CodeMatchParams {
  /// Side of a projector cell, projector px. 1 = every code word of a 1-px-stripe Gray code is
  /// its own cell. Larger cells (2: the statue set's 2x2 blocks) hold more camera pixels, so
  /// their centroids are steadier, at 1/cell^2 the point count.
  double cell_px = 1.0;
  /// A cell needs at least this many valid pixels in each camera.
  int min_pixels_per_cell = 1;
  /// Matches whose epipolar residual exceeds this are rejected, px. 20 px keeps the statue's
  /// approximate calibration (median 7.6 px, README sec. 1) and rejects the wrong camera
  /// assignment (median 74 px); an exact calibration gives < 1 px.
  double max_epipolar_px = 20.0;
  /// Below this fraction of common cells passing the residual check the pair fails (status).
  double min_inlier_fraction = 0.5;
  /// Frame of the points: World (the rig's) or Camera (camera A's).
  CloudFrame frame = CloudFrame::World;
  StereoParams stereo;
  /// Worker threads for the per-cell triangulation; 0 = oneTBB's default (the current arena).
  int threads = 0;
};

/// One matched projector cell.
struct CodeMatch {
  Eigen::Vector2d uv_a, uv_b;  ///< centroids of the cell's pixels (distorted pixels)
  int pixels_a = 0, pixels_b = 0;
  float texture = 0.0f;         ///< mean texture of A's pixels, DN
  double epipolar_px = 0.0;     ///< residual, see the file comment
  Eigen::Vector3d point;        ///< triangulated, in CodeMatchParams::frame
  double gap_mm = 0.0;          ///< common-perpendicular length of the two rays
  double uncertainty_mm = 0.0;  ///< see code_match_cloud
};

struct CodeMatchStats {
  size_t cells_a = 0, cells_b = 0;  ///< cells with >= min_pixels_per_cell valid pixels
  size_t common_cells = 0;          ///< seen by both cameras
  size_t rejected_epipolar = 0;     ///< residual > max_epipolar_px
  size_t rejected_geometry = 0;     ///< rays (nearly) parallel or meeting behind a camera
  size_t matched = 0;               ///< kept
  /// Epipolar residual over all common cells (before rejection), px.
  double residual_median_px = 0.0, residual_p90_px = 0.0;
  /// Over the kept matches, px.
  double inlier_residual_median_px = 0.0, inlier_residual_p90_px = 0.0;
};

struct CodeMatchResult {
  std::vector<CodeMatch> matches;  ///< kept, in cell order (vp-major), deterministic
  CodeMatchStats stats;
  std::string status;  ///< empty when the pair produced points, else the reason
  [[nodiscard]] bool ok() const { return status.empty(); }
};

/// Matches and triangulates two decoded maps of the same capture. Both maps must code both axes
/// (else status says so) and have their camera's size (else std::invalid_argument).
[[nodiscard]] CodeMatchResult match_codes(const ProjectorMap& map_a, const ProjectorMap& map_b,
                                          const PosedDevice& cam_a, const PosedDevice& cam_b,
                                          const CodeMatchParams& params);

/// Epipolar residual (px, camera B's undistorted pixels) of the distorted pixels uv_a, uv_b.
[[nodiscard]] double epipolar_residual_px(const PosedDevice& cam_a, const Eigen::Vector2d& uv_a,
                                          const PosedDevice& cam_b, const Eigen::Vector2d& uv_b);

/// The kept matches as an unorganized cloud, all valid, with the scalar fields "texture" (DN),
/// "uncertainty" (mm), "epipolar_px" and "gap_mm". uncertainty is residual-based, not a full
/// propagation: the point's displacement when B's centroid moves 1 px along its epipolar line
/// (the depth direction), times hypot(epipolar residual, 0.41 px). The residual stands in for the
/// unobservable along-line error (isotropic matching error assumed); 0.41 px = sqrt(2) / sqrt(12)
/// is the rounding-level floor of two centroids.
[[nodiscard]] PointCloud code_match_cloud(const CodeMatchResult& result);

}  // namespace inspect3d::sl
