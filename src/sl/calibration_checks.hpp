#pragma once
// Checks shared by the calibration solver, the capture loader and the calibration report
// (private to the sl module).
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/sl/calibration.hpp"
#include "inspect3d/sl/calibration_capture.hpp"

namespace inspect3d::sl::detail {

/// A checkerboard view must hold every corner; a ChArUco view any subset the detector accepted
/// (>= 4), with one in-range id per corner.
[[nodiscard]] bool board_ok(const PoseObservations& p, size_t cam, const BoardSpec& board);

/// The captures of one calibration share device names and sizes; InputError naming `where`.
void check_same_devices(const Rig& a, const Rig& b, const std::string& where);

/// load_pose + observe_pose for every directory, one at a time (memory holds one pose's frames),
/// after the checks that fail fast (no directory, a bad ChArUco description); `nominal` gets the
/// first pose's rig, which every other pose must match. `progress` (may be empty) is called with
/// (poses done, poses) after each pose.
[[nodiscard]] std::vector<PoseObservations> observe_poses(
    const std::vector<std::filesystem::path>& dirs, const CaptureCalibrationParams& params,
    Rig& nominal, const std::function<void(int, int)>& progress = {});

}  // namespace inspect3d::sl::detail
