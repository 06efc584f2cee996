#pragma once
// Binocular phase matching: two calibrated cameras and an UNCALIBRATED projector whose fringes
// code one projector axis (or both). The projector only labels the surface with a continuous
// code (the absolute phase, decoded as the projector coordinate up and/or vp); each valid pixel of
// camera A is matched to the sub-pixel position on its epipolar curve in camera B where B's
// decoded coordinate equals A's, and the calibrated pair triangulates it. This is how most
// two-camera fringe scanners work (one-axis fringes; e.g. OpenCV structured_light's examples).
//
//   const PhaseMatchResult r = match_phase(map_a, map_b, cam_a, cam_b, {});
//   if (r.ok()) use(r.cloud);   // organized on A's grid, like sl::triangulate's cloud
//
// Epipolar search (direct, no rectification): A's pixel ray, cut to [min_range_mm, max_range_mm]
// and to the part in front of B, projects into B's UNDISTORTED normalized image plane as a
// straight segment (Hartley & Zisserman, 2nd ed., sec. 9.1), clipped to B's image. Why not
// cv::stereoRectify: rectification resamples both maps, and A's points must stay on A's pixel
// grid (the organized cloud); a straight line in B's normalized plane handles any distortion
// exactly, because each sample on it is mapped to B's pixels through B's forward distortion
// (PinholeModel::distort, no iterative inverse per sample).
// The segment is sampled every sample_step_px (B px); each sample reads B's coded coordinate
// bilinearly from the 4 surrounding pixels, which must all be valid and must not differ by more
// than max_step_px (a phase jump: wrong unwrapping order, depth edge). The match is the crossing
// of A's value between two neighbouring samples k, k+1 whose difference is <= max_step_px and
// whose neighbours k-1 and k+2 rise or fall the same way (locally monotonic); it is located by
// linear interpolation refined by regula falsi on the bilinear interpolant. A line with no such
// crossing has no match; with several (a folded phase, e.g. behind an occlusion) the pixel is
// rejected as ambiguous. Speed: samples are read in blocks of 4, skipped when both block ends are
// invalid or on the same side of A's value (an accepted crossing's 4 samples always hold a block
// end), and a pixel that follows a match in its row first searches +-12 samples around the depth
// of that match (surfaces are mostly continuous); only when that window holds no crossing is the
// whole segment searched, so ambiguity is checked on the whole line for those pixels only (the
// left-right check covers the others).
//
// Axes: a one-axis code (x only, or y only) is searched on that axis. With two coded axes
// (SearchAxis::Auto) the axis that changes more along the epipolar lines (median over a
// subsample of A's pixels, measured on A's map along A's epipolar direction) is searched and the
// other one must agree at the match within other_axis_tolerance_px: that catches a wrong
// calibration as code_match's epipolar residual does.
//
// Left-right consistency: B's valid pixels are matched into A the same way; A's pixel p with
// match q in B is kept when B's match map, interpolated bilinearly at q, returns within
// consistency_px of p. It removes matches that B cannot see (occluded in B, the other side of a
// depth edge) and noise-driven false crossings. It cannot detect a wrong calibration with a one-
// axis code: epipolar geometry is symmetric (q on l(p) <=> p on l'(q)), so a wrong but
// self-consistent geometry round-trips too, and its rays meet in front of the cameras: with one
// axis the codes carry no redundancy to detect a wrong calibration (swapped cameras give a
// smooth, wrong surface). With two axes the other axis detects it (min_other_axis_agreement).
// The result fails when fewer than min_matched_fraction of A's valid pixels give a point.
//
// Triangulation: midpoint of the two rays (sl/triangulation.hpp, triangulate_midpoint), exact
// here because q lies on p's epipolar line.
// Uncertainty (first order, H&Z sec. 5.2): the match position s along the line solves
// phi_B(s) = phi_A, so  var(s) = (sigma_A^2 + sum_i w_i^2 sigma_Bi^2) / g^2  with w_i the
// bilinear weights of B's 4 pixels at the match, sigma the decoder's 1-sigma of the coordinate
// (ProjectorMap::sigma_up / sigma_vp, projector px) and g = d phi_B / d s the phase gradient
// along the line; then sigma_point = |d X / d s| sigma_s (X moves along A's ray), reported as
// "uncertainty" (mm, 1 sigma along camera A's ray), the same field sl::triangulate writes.
#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "inspect3d/core/camera.hpp"
#include "inspect3d/core/image.hpp"
#include "inspect3d/core/pattern.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/sl/projector_map.hpp"
#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::sl {

/// Which decoded coordinate is searched along the epipolar line.
enum class SearchAxis {
  Auto,  ///< the only coded axis, or with two the one most across the epipolar lines
  X,     ///< up (vertical fringes)
  Y,     ///< vp (horizontal fringes)
};

struct PhaseMatchParams {
  /// Accepted distance of the point from camera A's centre along its ray, mm: the depth range of
  /// the search (a shorter range means a shorter epipolar segment: faster, fewer false crossings).
  double min_range_mm = 1.0;
  double max_range_mm = 1e5;
  /// Spacing of the samples along the epipolar segment, B px. 1 px: a crossing is bracketed by
  /// samples whose 4-pixel footprints overlap, so no crossing between valid pixels is skipped.
  double sample_step_px = 1.0;
  /// Largest change of the coded coordinate between two neighbouring samples (and within one
  /// sample's 4 pixels), projector px. Typical gradients are 0.3-2 projector px per camera px; a
  /// wrong unwrapping order jumps by a whole period (>= 8 px for the usual periods).
  double max_step_px = 4.0;
  /// With two coded axes: largest difference of the other axis at the match, projector px.
  double other_axis_tolerance_px = 1.5;
  SearchAxis axis = SearchAxis::Auto;
  /// Left-right check: round trip A -> B -> A must return within this, A px. false skips it.
  bool check_consistency = true;
  double consistency_px = 1.0;
  /// Points whose 1-sigma uncertainty exceeds this are rejected, mm; <= 0 disables the check.
  double max_uncertainty_mm = 0.0;
  /// The result fails (status) when fewer than this fraction of A's valid pixels give a point.
  double min_matched_fraction = 0.05;
  /// Two axes: the result fails when the other axis agrees at fewer than this fraction of the
  /// crossings found (an exact calibration: ~100 %; swapped cameras in the tests: 16 %).
  double min_other_axis_agreement = 0.5;
  CloudFrame frame = CloudFrame::World;  ///< World (the rig's) or Camera (camera A's)
  StereoParams stereo;
  /// Worker threads for the pixel loops; 0 = oneTBB's default (the current arena).
  int threads = 0;
};

struct PhaseMatchStats {
  Axis axis = Axis::X;              ///< the searched axis
  size_t valid_a = 0;               ///< valid pixels of A's map (searched)
  size_t no_crossing = 0;           ///< no sample pair brackets A's value on the segment
  size_t ambiguous = 0;             ///< more than one crossing
  size_t rejected_jump = 0;         ///< crossings only where the phase jumps or is not monotonic
  size_t rejected_other_axis = 0;   ///< two axes: the other axis disagrees
  size_t rejected_consistency = 0;  ///< left-right round trip missed
  size_t rejected_geometry = 0;     ///< rays parallel, behind a camera or out of range
  size_t rejected_uncertainty = 0;  ///< above max_uncertainty_mm
  size_t matched = 0;               ///< points in the cloud
  /// Left-right round-trip distance over the pixels checked, A px.
  double consistency_median_px = 0.0, consistency_p90_px = 0.0;
};

struct PhaseMatchResult {
  /// Organized on A's grid (invalid points (0,0,0)); scalar fields "uncertainty" (mm, 1 sigma
  /// along A's ray), "texture" (DN, A's map), "sigma_match_px" (1 sigma of the match along B's
  /// epipolar line, B px) and "roundtrip_px" (left-right distance, A px; 0 when unchecked).
  PointCloud cloud;
  /// Match in B (distorted B pixels) of every A pixel that got a point, NaN elsewhere.
  ImageF match_x, match_y;
  PhaseMatchStats stats;
  std::string status;  ///< empty when the pair produced points, else the reason
  [[nodiscard]] bool ok() const { return status.empty(); }
};

/// Matches every valid pixel of map_a along its epipolar line in map_b and triangulates. Throws
/// InputError naming the map when a map's size differs from its camera's, or when params.axis
/// names an axis a map does not code. Expected failures (no common view, too few matches) are
/// reported in status.
[[nodiscard]] PhaseMatchResult match_phase(const ProjectorMap& map_a, const ProjectorMap& map_b,
                                           const PosedDevice& cam_a, const PosedDevice& cam_b,
                                           const PhaseMatchParams& params);

}  // namespace inspect3d::sl
