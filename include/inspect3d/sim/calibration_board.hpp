#pragma once
// A simulated checkerboard calibration target: a flat plate whose albedo texture is the board
// (plain checkers, or any pattern given as an image, e.g. a ChArUco board), and a set of board
// poses in front of a rig for calibration captures.
//
// Board frame (the one sl::BoardSpec::object_points uses): origin at the first inner corner,
// x along a row of inner corners, y down the columns, z = x cross y pointing away from the
// viewer (OpenCV's convention: the camera sees the board's z = 0 face from -z). Inner corner
// (i, j) is at square_mm * (i, j, 0).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {

struct BoardSceneParams {
  int cols = 9;            ///< inner corners per row (squares per row = cols + 1)
  int rows = 7;            ///< inner corners per column
  double square_mm = 3.5;  ///< fits 10 x 8 squares (35 x 28 mm) in the default rig's field
  int margin_squares = 1;  ///< white quiet zone around the checkers (findChessboardCorners
                           ///< needs one to see the outer squares' edges)
  /// Texels per square side. The renderer interpolates the texture bilinearly between texel
  /// centres, so an edge is a ramp one texel wide placed exactly on the square boundary (texel
  /// centres straddle it); 16 keeps that ramp near a camera pixel in the default rig.
  int texels_per_square = 16;
  double black = 0.05;  ///< texture value of black squares (printed black reflects ~5 %)
  double white = 1.0;   ///< texture value of white squares and the margin
  double albedo = 0.8;  ///< plate albedo (matte, Lambertian)
  /// A board pattern replacing the checkers, e.g. a ChArUco board from
  /// sl::charuco_board_image: (cols + 1) x (rows + 1) squares of texels_per_square texels each
  /// (so (cols + 1) * texels_per_square wide), 0 .. 255 mapped to black .. white, row = board y.
  /// The margin stays white. Empty = the plain checkerboard. ChArUco markers need several
  /// texels per marker bit: 5x5 markers of 0.75 squares with 56 texels per square get 6.
  ImageU8 pattern;
};

/// One plate (two triangles) carrying the checkerboard texture, placed at world_from_board.
[[nodiscard]] Scene make_board_scene(const BoardSceneParams& board,
                                     const Eigen::Isometry3d& world_from_board);

struct BoardPoseParams {
  int count = 8;  ///< number of poses (>= 3 for calibration)
  /// Centre of the inner-corner grid is placed at target + offsets. The default rig's camera and
  /// projector axes meet at the world origin at their focus distance (150 mm).
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  double max_tilt_rad = 0.5235987755982988;   ///< 30 deg: Zhang's method needs tilted views
  double max_offset_mm = 3.0;                 ///< lateral offset of the board centre
  double max_depth_offset_mm = 4.0;           ///< along world z (stay inside the depth of field)
  double max_spin_rad = 0.17453292519943295;  ///< 10 deg in-plane rotation
};

/// Deterministic poses (no randomness): tilt axes spread evenly around the board normal, tilt
/// angles alternating between max_tilt and half of it, small offsets and spins that vary per
/// pose. The board faces +z world (towards the default rig, which looks down -z); its x axis is
/// world x and its y axis world -y (image down in the default rig) before tilting.
[[nodiscard]] std::vector<Eigen::Isometry3d> board_poses(const BoardSceneParams& board,
                                                         const BoardPoseParams& params);

}  // namespace inspect3d::sim
