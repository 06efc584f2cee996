#pragma once
// Camera and projector calibration from board observations (Zhang's method as implemented by
// cv::calibrateCamera; the projector is calibrated as an inverse camera from its corner
// coordinates, Moreno & Taubin 2012 sec. 3), then extrinsics by cv::stereoCalibrate with the
// intrinsics fixed. The result is a core Rig: camera 0 is the world frame, every other device's
// pose is dev_from_cam0 (the projector's is projector_from_camera).
#include <Eigen/Core>
#include <array>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/core/rig.hpp"
#include "inspect3d/sl/calibration_corners.hpp"

namespace inspect3d::sl {

/// cv::calibrateCamera flags as named switches (all off = OpenCV's default: fx, fy, cx, cy and
/// k1, k2, p1, p2, k3 all estimated). With use_intrinsic_guess off the initial K has
/// c = ((w-1)/2, (h-1)/2) and fx = fy, which is what FIX_PRINCIPAL_POINT / FIX_ASPECT_RATIO keep.
struct IntrinsicsFlags {
  bool use_intrinsic_guess = false;  ///< start from the nominal K (else OpenCV's own guess)
  bool fix_aspect_ratio = false;     ///< fx / fy held at its initial value
  bool fix_principal_point = false;  ///< cx, cy held at their initial value
  bool zero_tangent_dist = false;    ///< p1 = p2 = 0
  bool fix_k1 = false;
  bool fix_k2 = false;
  bool fix_k3 = false;
};

/// Levenberg-Marquardt stopping rule of calibrateCamera / stereoCalibrate. OpenCV's default
/// (30 iterations) can stop far from the optimum when the problem is ill-conditioned: on the
/// procam data (4 views, 5 distortion terms, principal point near the image edge) the projector
/// is still moving after 30 iterations (f 1946.8 -> 1892.5 px, RMS 0.271 -> 0.217 px) and
/// converges by 100 whatever the start. 500 costs milliseconds for boards of < 1000 corners.
struct SolverCriteria {
  int max_iterations = 500;
  double epsilon = 2.220446049250313e-16;  ///< relative parameter change (OpenCV: DBL_EPSILON)
};

/// Intrinsics of one device from its views of the board.
struct DeviceCalibration {
  PinholeModel model;
  double rms_px = 0.0;  ///< reprojection RMS over all points (calibrateCamera)
  int views = 0;
  int points = 0;
  std::vector<Eigen::Isometry3d> dev_from_board;  ///< one per view
  std::vector<double> view_rms_px;
};

/// Corners of the board in one device for one pose. Points are matched to `object_index`
/// (index into BoardSpec::object_points), so skipped corners are simply absent.
struct ViewPoints {
  std::vector<int> object_index;
  std::vector<Eigen::Vector2d> image_points;
};

/// calibrateCamera on the views (each needs >= 4 points; views with fewer are an error).
/// `nominal` gives the image size (and K when flags.use_intrinsic_guess). Throws InputError when
/// there are fewer than `min_views` views or the result is not finite.
[[nodiscard]] DeviceCalibration calibrate_intrinsics(const std::vector<ViewPoints>& views,
                                                     const BoardSpec& board,
                                                     const PinholeModel& nominal,
                                                     const IntrinsicsFlags& flags, int min_views,
                                                     const std::string& device_name,
                                                     const SolverCriteria& criteria = {});

struct StereoCalibration {
  Eigen::Isometry3d b_from_a = Eigen::Isometry3d::Identity();  ///< x_b = R x_a + t (mm)
  double rms_px = 0.0;  ///< stereoCalibrate's RMS over the points of both devices
  int views = 0;
  int points = 0;  ///< points per device (the common corners)
};

/// cv::stereoCalibrate with CALIB_FIX_INTRINSIC on the corners seen by both devices in each view
/// (views_a[i] and views_b[i] are the same board pose; views with < 4 common corners are
/// dropped). Throws InputError when no view remains or the result is not finite.
[[nodiscard]] StereoCalibration calibrate_stereo(const std::vector<ViewPoints>& views_a,
                                                 const std::vector<ViewPoints>& views_b,
                                                 const BoardSpec& board, const PinholeModel& a,
                                                 const PinholeModel& b,
                                                 const std::string& pair_name,
                                                 const SolverCriteria& criteria = {});

/// Everything observed in one board pose: per camera, the corners (empty = board not found) and
/// their projector coordinates (same order, nullopt = skipped).
struct PoseObservations {
  std::string name;  ///< for messages (the pose directory)
  std::vector<BoardDetection> cameras;
  std::vector<std::vector<std::optional<Eigen::Vector2d>>> projector;  ///< [camera][corner]
};

struct SolveParams {
  BoardSpec board;
  IntrinsicsFlags camera_flags;
  IntrinsicsFlags projector_flags;
  SolverCriteria criteria;
  bool calibrate_projector = true;  ///< false: cameras only (projector left as nominal)
  int min_poses = 3;  ///< fewer usable poses than this is an error (3 = Zhang's minimum for K)
};

struct CalibrationResult {
  Rig rig;  ///< the nominal rig with calibrated models and poses (camera 0 = world)
  std::vector<DeviceCalibration> cameras;
  std::optional<DeviceCalibration> projector;
  std::optional<StereoCalibration> projector_stereo;  ///< projector_from_cam0
  std::vector<StereoCalibration> camera_stereo;       ///< cam_i_from_cam0, i >= 1
  std::vector<std::string> used_poses;
  std::vector<std::string> skipped_poses;  ///< "name: reason"
};

/// Solves the rig from observations. Camera i's intrinsics use the poses where it found the
/// board; the projector's use camera 0's projector corners. For boards that look the same turned
/// by 180 deg, camera i's corner order is first matched to camera 0's through their projector
/// coordinates (needed for camera-camera extrinsics). Throws InputError (naming the poses)
/// when no camera found the board anywhere, fewer than min_poses poses are usable, or a result is
/// not finite.
[[nodiscard]] CalibrationResult solve_calibration(const std::vector<PoseObservations>& poses,
                                                  const Rig& nominal, const SolveParams& params);

/// Summary for reports and the CLI: RMS per device, K, distortion, extrinsics (units in keys).
[[nodiscard]] nlohmann::json calibration_summary_json(const CalibrationResult& r);

}  // namespace inspect3d::sl
