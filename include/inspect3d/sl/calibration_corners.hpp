#pragma once
// Calibration board corners in a camera image, and their projector coordinates.
//
// Camera corners: cv::findChessboardCorners (+ optional cv::cornerSubPix) on an 8-bit image of the
// board (the white reference frame, or the fringe modulation); for ChArUco boards
// cv::aruco::detectMarkers + interpolateCornersCharuco, which give any subset of the corners
// with their ids (a partly visible board still calibrates).
// Projector corners: Moreno & Taubin, "Simple, Accurate, and Robust Projector-Camera Calibration"
// (3DIMPVT 2012), sec. 3.2 "local homographies": for each camera corner, a homography
// camera -> projector is fitted to the decoded pixels in a window around it, and the corner is
// mapped through it. This keeps sub-pixel corner accuracy although each pixel's decoded
// coordinate is noisy or integer (Gray code), and it needs no projector distortion model.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "inspect3d/core/image.hpp"
#include "inspect3d/sl/projector_map.hpp"

namespace inspect3d::sl {

enum class BoardType {
  Checkerboard,  ///< plain checkers: every inner corner must be found (cv::findChessboardCorners)
  Charuco,       ///< checkers with ArUco markers in the white squares: any subset of corners,
                 ///< each identified by its id (calibration_charuco.hpp)
};

/// A planar calibration board: `cols` x `rows` INNER corners, square side `square_mm`.
/// Object point of corner i (the order cv::findChessboardCorners returns, row by row; for a
/// ChArUco board, i is OpenCV's ChArUco corner id):
///   square_mm * (i mod cols, i div cols, 0)   in the board frame (mm).
/// A ChArUco board of squares_x x squares_y squares has cols = squares_x - 1 and
/// rows = squares_y - 1; its markers sit in the squares whose (x + y) is odd, counted from the
/// top-left square (which is black), as cv::aruco::CharucoBoard lays them out.
struct BoardSpec {
  int cols = 9;  ///< inner corners per row
  int rows = 7;  ///< inner corners per column
  double square_mm = 75.0;
  BoardType type = BoardType::Checkerboard;
  /// ChArUco only: marker side; 0 = 0.75 * square_mm (the usual print ratio). Must be
  /// < square_mm: the marker needs a white border inside its square.
  double marker_mm = 0.0;
  /// ChArUco only: OpenCV predefined dictionary name (DICT_4X4_50 ... DICT_7X7_1000,
  /// DICT_ARUCO_ORIGINAL, DICT_APRILTAG_16h5/25h9/36h10/36h11). It must hold at least
  /// (cols + 1) (rows + 1) / 2 markers. 5x5 bits: large enough cells at a few px per bit.
  std::string dictionary = "DICT_5X5_100";

  [[nodiscard]] int corner_count() const { return cols * rows; }
  [[nodiscard]] std::vector<Eigen::Vector3d> object_points() const;
  [[nodiscard]] double marker_side_mm() const {
    return marker_mm > 0.0 ? marker_mm : 0.75 * square_mm;
  }
  [[nodiscard]] int marker_count() const { return (cols + 1) * (rows + 1) / 2; }
};

/// Throws InputError naming the field ("<where>: board.marker_mm: ...") when the board cannot be
/// used: fewer than 2 x 2 inner corners, square_mm <= 0, and for ChArUco marker_mm >= square_mm,
/// an unknown dictionary, or a dictionary with fewer markers than the board needs.
void validate_board(const BoardSpec& board, const std::string& where);

/// Number of markers in an OpenCV predefined dictionary, or nullopt for an unknown name.
[[nodiscard]] std::optional<int> dictionary_size(const std::string& name);

struct CornerDetectParams {
  bool adaptive_threshold = true;  ///< CALIB_CB_ADAPTIVE_THRESH (both reference recipes use it)
  bool normalize_image = true;     ///< CALIB_CB_NORMALIZE_IMAGE (OpenCV's default; SLStudio: off)
  /// cornerSubPix half window (OpenCV winSize, so the window is 2n+1 px wide); 0 = no sub-pixel
  /// refinement (the procam recipe). 5 is SLStudio's choice: larger than the corner blur, smaller
  /// than a square (>= 20 px in both real sets).
  int subpix_half_window_px = 5;
  int subpix_zero_zone_px = 1;  ///< cornerSubPix zeroZone half size (-1 = none)
  /// ChArUco: a corner is interpolated only where this many of its (up to 2) neighbouring
  /// markers were decoded (cv::aruco::interpolateCornersCharuco minMarkers; OpenCV's default 2:
  /// one marker alone gives a poorer local homography). The cornerSubPix settings above apply
  /// to checkerboards only.
  int charuco_min_markers = 2;
  /// ChArUco: cornerSubPix half window applied to interpolateCornersCharuco's corners (0 = use
  /// them as they are). OpenCV 4.6's own refinement leaves them ~(0.5, 0.5) px off on an exact
  /// warp of its drawing (0.69 px mean); cornerSubPix brings that to 0.03 px. The window must
  /// stay inside the white gap between the corner and the markers ((square - marker) / 2,
  /// ~5 px at 40 px squares): 3 px did on strongly tilted views where 5 px pulled corners up to
  /// 0.8 px towards the marker edges.
  int charuco_subpix_half_window_px = 3;
  /// ChArUco: fewest corners for a view to count as found. calibrateCamera needs 4 per view;
  /// 6 spanning >= 2 rows and 2 columns keeps a view from being a nearly collinear strip.
  int charuco_min_corners = 6;
};

struct BoardDetection {
  bool found = false;
  std::vector<Eigen::Vector2d> corners;  ///< camera pixels, order as BoardSpec::object_points
  /// Object point index of each corner (ChArUco ids). Empty for a checkerboard: then corners
  /// holds every corner in object-point order.
  std::vector<int> ids;
  int markers = 0;     ///< ChArUco markers decoded (0 for a checkerboard)
  std::string reason;  ///< why found is false (ChArUco only; empty otherwise)

  /// Object point index of corners[i].
  [[nodiscard]] int id(size_t i) const { return ids.empty() ? static_cast<int>(i) : ids[i]; }
};

/// Finds the board in an 8-bit image. Not finding it is an expected outcome (found = false).
/// ChArUco boards go to detect_charuco (calibration_charuco.hpp).
[[nodiscard]] BoardDetection detect_board(const ImageU8& image, const BoardSpec& board,
                                          const CornerDetectParams& params);

/// Converts an image in DN to 8 bits for corner detection: value * scale, rounded and saturated
/// to [0, 255] (what SLStudio does with its float modulation image).
[[nodiscard]] ImageU8 to_u8_saturated(const ImageF& image, double scale);

enum class HomographyMethod {
  LeastSquares,  ///< cv::findHomography method 0 (the procam recipe)
  Lmeds,         ///< least median of squares (SLStudio): robust to mis-decoded pixels
  Ransac,        ///< RANSAC with `ransac_threshold_px`
};

/// Local-homography parameters. Defaults are the procam (Moreno-Taubin reference code) recipe.
struct ProjectorCornerParams {
  /// Window half size around the rounded corner: (2n+1)^2 px. procam: ceil(1280/180) = 8
  /// (17 x 17); SLStudio: 10. It must span several decoded code words but stay inside the
  /// board's plane, so a few percent of a square side.
  int half_window_px = 8;
  /// Fewest valid decoded pixels for a fit; below it the corner is skipped. procam: 64 (= 8^2),
  /// SLStudio: 50. Eight unknowns need >= 4 pixels; many more average out the decode noise.
  int min_pixels = 64;
  HomographyMethod method = HomographyMethod::LeastSquares;
  double ransac_threshold_px = 1.0;  ///< projector px, RANSAC only
};

/// Projector coordinates (up, vp) of each camera corner; nullopt where the window held fewer
/// than `min_pixels` valid decoded pixels or the fit failed. The map must code both axes.
[[nodiscard]] std::vector<std::optional<Eigen::Vector2d>> projector_corners(
    const ProjectorMap& map, const std::vector<Eigen::Vector2d>& camera_corners,
    const ProjectorCornerParams& params);

}  // namespace inspect3d::sl
