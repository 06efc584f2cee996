#pragma once
// What a calibration estimated, and how well: the 1-sigma of every estimated parameter
// (sl/calibration_uncertainty.hpp) and the per-view reprojection RMS, for the rig file that
// `inspect3d calibrate` writes (docs/rig-formats.md, "Calibration output").
#include <filesystem>
#include <functional>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <vector>

#include "inspect3d/sl/calibration.hpp"
#include "inspect3d/sl/calibration_capture.hpp"
#include "inspect3d/sl/calibration_uncertainty.hpp"

namespace inspect3d::sl {

struct RigUncertainty {
  std::vector<IntrinsicsUncertainty> cameras;  ///< one per rig camera
  std::optional<IntrinsicsUncertainty> projector;
  std::vector<ExtrinsicsUncertainty> camera_stereo;  ///< cam_i_from_cam0, i >= 1
  std::optional<ExtrinsicsUncertainty> projector_stereo;
};

/// The uncertainties of solve_calibration's result `r` on the observations it was solved from.
/// The views are rebuilt as solve_calibration builds them; each is checked against the result
/// (its reprojection RMS at the solution must equal the recorded view RMS), so a mismatch is an
/// Error, never a wrong sigma.
[[nodiscard]] RigUncertainty rig_uncertainty(const std::vector<PoseObservations>& poses,
                                             const CalibrationResult& r, const SolveParams& params);

struct CalibrationRun {
  CalibrationResult result;
  RigUncertainty uncertainty;
  /// Empty when `uncertainty` holds every device; else why it could not be computed (the
  /// calibration itself stands, written without sigmas).
  std::string uncertainty_status;
};

/// calibrate_captures (same checks and result) plus rig_uncertainty on the same observations;
/// a failure of the latter is recorded in uncertainty_status, not thrown. `progress` (may be
/// empty) is called with (poses loaded and observed, poses) after each pose.
[[nodiscard]] CalibrationRun calibrate_captures_with_uncertainty(
    const std::vector<std::filesystem::path>& dirs, const CaptureCalibrationParams& params,
    const std::function<void(int done, int total)>& progress = {});

/// The rig as calibrated, holding only what was estimated: cameras' and (unless cameras only)
/// the projector's width, height, K, distortion, R, t (no lens, sensor or radiometry; a projector
/// not calibrated is written "calibrated": false with its size), plus a "calibration" object
/// per device (rms_px, views, per-view RMS with the pose names, each estimated parameter's value
/// and sigma) and per extrinsic pair (sigma of rotation, rad, and translation, mm). Readable by
/// rig_from_json, which ignores the "calibration" objects.
[[nodiscard]] nlohmann::json calibrated_rig_json(const CalibrationRun& run);

}  // namespace inspect3d::sl
