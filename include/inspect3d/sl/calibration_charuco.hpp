#pragma once
// ChArUco calibration boards (OpenCV 4.6 contrib aruco: cv::aruco::CharucoBoard,
// detectMarkers, interpolateCornersCharuco). A ChArUco board is a checkerboard whose white
// squares carry ArUco markers; the decoded markers identify the corners around them, so a view
// that shows only part of the board (or has some squares occluded or saturated) still gives
// corners with known object points. The corner ids are OpenCV's ChArUco corner ids, which are
// the BoardSpec object-point indices (calibration_corners.hpp).
#include "inspect3d/core/image.hpp"
#include "inspect3d/sl/calibration_corners.hpp"

namespace inspect3d::sl {

/// ChArUco corners in an 8-bit image: markers by cv::aruco::detectMarkers (default detector
/// parameters), corners by interpolateCornersCharuco (local homographies from the markers), then
/// cv::cornerSubPix (params.charuco_subpix_half_window_px). found = at least
/// params.charuco_min_corners corners spanning >= 2 rows and >= 2 columns of the grid; otherwise
/// `reason` says what was missing. Throws InputError for an invalid board (validate_board).
[[nodiscard]] BoardDetection detect_charuco(const ImageU8& image, const BoardSpec& board,
                                            const CornerDetectParams& params);

/// The board as cv::aruco::CharucoBoard::draw renders it, without margin: an image of
/// (cols + 1) x (rows + 1) squares of exactly `px_per_square` pixels (0 black, 255 white), pixel
/// row = board y. For printing and for the simulator's board texture.
[[nodiscard]] ImageU8 charuco_board_image(const BoardSpec& board, int px_per_square);

}  // namespace inspect3d::sl
