#pragma once
// Capture -> point clouds: for each camera, decode its frames (sl/decode.hpp) and triangulate the
// projector map against the rig's projector (sl/triangulation.hpp).
//
// Uncalibrated projector (RigProjector::calibrated == false, e.g. the statue set): the projector
// only labels the surface, so the selected cameras are triangulated against each other by
// matching their decoded projector cells (sl/code_match.hpp). The first selected camera is the
// reference and is paired with every other one: one CameraCloud per pair (camera = reference,
// partner = the other), unorganized (one point per matched projector cell), in the world frame
// (or the reference camera's, CloudFrame::Camera). Pairs not involving the reference would
// measure the same cells again. Fewer than 2 selected cameras then throw InputError.
//
//   const Capture cap = load_capture(dir);
//   const ReconstructResult r = reconstruct(cap, {});
//   for (const CameraCloud& c : r.cameras) if (c.ok()) use(c.cloud);
//
// A camera that yields no point is not an error: its CameraCloud carries the reason in `status`
// ("no valid pixels in the projector map: ...", "no pixel triangulated (...)"). Bad requests
// (an unknown camera name) throw InputError.
#include <string>
#include <vector>

#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/sl/code_match.hpp"
#include "inspect3d/sl/decode.hpp"
#include "inspect3d/sl/projector_map.hpp"
#include "inspect3d/sl/triangulation.hpp"

namespace inspect3d::sl {

struct ReconstructParams {
  /// Decoder settings. bit_depth is always taken from the capture's manifest.
  DecodeParams decode;
  /// true: decode.min_modulation_dn and decode.gray_min_diff_dn are stated for 8-bit frames and
  /// scaled by (2^bits - 1) / 255 to each camera's bit depth (as DecodeParams::for_bit_depth).
  bool thresholds_for_8bit = true;
  /// true: when decode has no noise model of its own (noise_sigma_dn == 0, no sensor), give it
  /// the rig camera's SensorModel for sigma_up (every manifest has one; a rig JSON without a
  /// "sensor" gets SensorModel's defaults). false: the decoder's estimate from the frames, which
  /// for 4-step phase has one degree of freedom per pixel and, on 8-bit frames, is exactly 0 for
  /// ~17 % of the pixels of a simulated plane (noise on): those points would claim 0 uncertainty.
  bool noise_from_rig_sensor = true;
  TriangulationParams triangulation;
  /// Camera-camera matching (uncalibrated projector only). Its frame is taken from
  /// triangulation.frame.
  CodeMatchParams code_match;
  /// Cameras to reconstruct, by rig name; empty = all.
  std::vector<std::string> cameras;
  /// Fill PointCloud::colors with the texture as gray (texture / DN_max * 255).
  bool colors = true;
  /// Keep each camera's ProjectorMap in the result (for diagnostics; ~30 bytes per pixel).
  bool keep_maps = false;
};

struct CameraCloud {
  std::string camera;
  /// Camera-camera pairs only: the other camera (then `cloud` is unorganized, see code_match_cloud,
  /// `matching` holds the match statistics and stats.decoded / triangulated count common cells /
  /// points).
  std::string partner;
  PointCloud cloud;  ///< organized on the camera grid, see TriangulationResult::cloud
  TriangulationStats stats;
  CodeMatchStats matching;
  std::string status;  ///< empty when the camera produced points, else the reason
  ProjectorMap map;    ///< only with ReconstructParams::keep_maps
  [[nodiscard]] bool ok() const { return status.empty(); }
};

struct ReconstructResult {
  /// In the order of the rig (or of params.cameras); with an uncalibrated projector one entry per
  /// camera pair (reference, other) in that order.
  std::vector<CameraCloud> cameras;
  /// Empty when at least one camera produced points; else "camNAME: reason; ...".
  std::string status;
  [[nodiscard]] bool ok() const { return status.empty(); }
  [[nodiscard]] size_t point_count() const;
};

/// Per-camera rays cached across captures of the same rig (make_camera_rays is the expensive,
/// capture-independent part). Entries are rebuilt when a camera's intrinsics change.
struct RayCache {
  std::vector<CameraRays> cameras;  ///< indexed like the rig's cameras
};

/// Throws InputError when the rig's projector is not calibrated (RigProjector::calibrated) and
/// fewer than 2 cameras are selected.
[[nodiscard]] ReconstructResult reconstruct(const Capture& capture,
                                            const ReconstructParams& params);
/// Same, reusing (and filling) `cache`.
[[nodiscard]] ReconstructResult reconstruct(const Capture& capture, const ReconstructParams& params,
                                            RayCache& cache);

/// The decoder settings reconstruct() uses for camera `cam` of `capture` (exposed for tests and
/// for tools that decode on their own).
[[nodiscard]] DecodeParams decode_params_for(const Capture& capture, size_t cam,
                                             const ReconstructParams& params);

}  // namespace inspect3d::sl
