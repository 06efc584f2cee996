// Simulated checkerboard target (see calibration_board.hpp for the board frame).
#include "inspect3d/sim/calibration_board.hpp"

#include <cmath>
#include <string>
#include <utility>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sim {

namespace {

// The custom pattern placed on the squares area of `tex` (margin left white); texel layout as
// checker_texture's, so the pattern's square boundaries fall where the checkers' do.
ImageF pattern_texture(const BoardSceneParams& b, ImageF tex) {
  const int n = b.texels_per_square, off = b.margin_squares * n;
  const int w = (b.cols + 1) * n, h = (b.rows + 1) * n;
  if (b.pattern.width != w || b.pattern.height != h)
    throw InputError("board scene: pattern: " + std::to_string(b.pattern.width) + " x " +
                     std::to_string(b.pattern.height) + " px, need (cols + 1) x (rows + 1) " +
                     "squares of texels_per_square = " + std::to_string(w) + " x " +
                     std::to_string(h));
  const double scale = (b.white - b.black) / 255.0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      tex(x + off, y + off) = static_cast<float>(b.black + scale * b.pattern(x, y));
  return tex;
}

// Checker texture covering squares -1-margin .. cols+margin (in square units from the first
// inner corner). Texel (x, y) has its centre at board coordinate origin + (x, y) * texel with
// origin = -(1 + margin) * square + texel / 2, so square boundaries fall halfway between texel
// centres and the bilinear ramp is centred on them.
ImageF checker_texture(const BoardSceneParams& b) {
  const int n = b.texels_per_square;
  const int squares_x = b.cols + 1 + 2 * b.margin_squares;
  const int squares_y = b.rows + 1 + 2 * b.margin_squares;
  ImageF tex(squares_x * n, squares_y * n, static_cast<float>(b.white));
  if (!b.pattern.empty()) return pattern_texture(b, std::move(tex));
  for (int y = 0; y < tex.height; ++y) {
    for (int x = 0; x < tex.width; ++x) {
      const int sx = x / n - b.margin_squares, sy = y / n - b.margin_squares;  // 0 = outer square
      const bool inside = sx >= 0 && sx <= b.cols && sy >= 0 && sy <= b.rows;
      if (inside && (sx + sy) % 2 == 0) tex(x, y) = static_cast<float>(b.black);
    }
  }
  return tex;
}

}  // namespace

Scene make_board_scene(const BoardSceneParams& b, const Eigen::Isometry3d& world_from_board) {
  const double s = b.square_mm, texel = s / b.texels_per_square;
  const double lo = -(1 + b.margin_squares) * s;
  const double hi_x = (b.cols + b.margin_squares) * s, hi_y = (b.rows + b.margin_squares) * s;
  MeshObject plate;
  plate.name = "calibration_board";
  for (const Eigen::Vector3d& c : {Eigen::Vector3d(lo, lo, 0), Eigen::Vector3d(hi_x, lo, 0),
                                   Eigen::Vector3d(hi_x, hi_y, 0), Eigen::Vector3d(lo, hi_y, 0)})
    plate.mesh.vertices.push_back((world_from_board * c).cast<float>());
  // Faces towards -z of the board (the viewer); the renderer treats surfaces as two-sided anyway.
  plate.mesh.triangles.emplace_back(0, 2, 1);
  plate.mesh.triangles.emplace_back(0, 3, 2);
  plate.material = material_by_name("matte_plaster");
  plate.material.name = "checkerboard";
  plate.material.albedo = b.albedo;
  plate.material.texture = checker_texture(b);
  plate.material.texture_origin =
      world_from_board * Eigen::Vector3d(lo + texel / 2, lo + texel / 2, 0);
  plate.material.texture_u = world_from_board.linear() * Eigen::Vector3d(texel, 0, 0);
  plate.material.texture_v = world_from_board.linear() * Eigen::Vector3d(0, texel, 0);
  Scene scene;
  scene.name = "calibration_board";
  scene.meshes.push_back(std::move(plate));
  scene.truth_json = "{\"board\": {\"cols\": " + std::to_string(b.cols) +
                     ", \"rows\": " + std::to_string(b.rows) +
                     ", \"square_mm\": " + std::to_string(s) +
                     (b.pattern.empty() ? "" : ", \"pattern\": \"custom\"") + "}}";
  return scene;
}

std::vector<Eigen::Isometry3d> board_poses(const BoardSceneParams& b, const BoardPoseParams& p) {
  // Board x = world x, board y = world -y, board z = world -z (faces the rig at +z).
  Eigen::Matrix3d base;
  base << 1, 0, 0, 0, -1, 0, 0, 0, -1;
  const Eigen::Vector3d grid_centre(0.5 * (b.cols - 1) * b.square_mm,
                                    0.5 * (b.rows - 1) * b.square_mm, 0.0);
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < p.count; ++k) {
    const double phase = 2.0 * M_PI * k / p.count;
    const double tilt = (k % 2 == 0 ? 1.0 : 0.5) * p.max_tilt_rad;
    const Eigen::Vector3d tilt_axis(std::cos(phase + 0.3), std::sin(phase + 0.3), 0.0);
    const double spin = p.max_spin_rad * std::sin(2.3 * k + 0.5);
    const Eigen::Matrix3d R = Eigen::AngleAxisd(tilt, tilt_axis).toRotationMatrix() * base *
                              Eigen::AngleAxisd(spin, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d offset(p.max_offset_mm * std::sin(1.7 * k + 0.2),
                                 p.max_offset_mm * std::cos(1.3 * k + 0.9),
                                 p.max_depth_offset_mm * std::sin(2.9 * k + 1.1));
    Eigen::Isometry3d world_from_board = Eigen::Isometry3d::Identity();
    world_from_board.linear() = R;
    world_from_board.translation() = p.target + offset - R * grid_centre;
    poses.push_back(world_from_board);
  }
  return poses;
}

}  // namespace inspect3d::sim
