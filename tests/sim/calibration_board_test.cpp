// The board plate's texture: a custom pattern (e.g. a ChArUco drawing) is placed exactly where
// the checkers are, so a pattern that IS the checkerboard reproduces the checker texture.
#include "inspect3d/sim/calibration_board.hpp"

#include <gtest/gtest.h>

#include "inspect3d/core/error.hpp"

namespace inspect3d::sim {
namespace {

// The checkerboard drawn as a pattern image: (cols + 1) x (rows + 1) squares of n texels, the
// top-left square black (the parity of the built-in checkers and of OpenCV's ChArUco boards).
ImageU8 checker_pattern(const BoardSceneParams& b) {
  const int n = b.texels_per_square;
  ImageU8 img((b.cols + 1) * n, (b.rows + 1) * n, 255);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if ((x / n + y / n) % 2 == 0) img(x, y) = 0;
  return img;
}

TEST(BoardScene, CheckerPatternReproducesTheCheckerTexture) {
  BoardSceneParams plain;
  plain.cols = 5, plain.rows = 4, plain.texels_per_square = 8;
  BoardSceneParams patterned = plain;
  patterned.pattern = checker_pattern(plain);
  const Eigen::Isometry3d pose = board_poses(plain, BoardPoseParams{}).front();
  const Scene a = make_board_scene(plain, pose), b = make_board_scene(patterned, pose);
  const ImageF& ta = a.meshes.at(0).material.texture;
  const ImageF& tb = b.meshes.at(0).material.texture;
  ASSERT_EQ(ta.width, tb.width);
  ASSERT_EQ(ta.height, tb.height);
  // black + (white - black) * 255 / 255 may differ from white by one float rounding.
  for (int y = 0; y < ta.height; ++y)
    for (int x = 0; x < ta.width; ++x) ASSERT_NEAR(ta(x, y), tb(x, y), 1e-6f) << x << ", " << y;
  // The mapping onto the plate is the same.
  EXPECT_TRUE(a.meshes[0].material.texture_origin.isApprox(b.meshes[0].material.texture_origin));
  EXPECT_EQ(a.meshes[0].mesh.vertices, b.meshes[0].mesh.vertices);
}

TEST(BoardScene, PatternOfTheWrongSizeNamesTheField) {
  BoardSceneParams b;
  b.pattern = ImageU8(100, 80, 255);
  try {
    (void)make_board_scene(b, Eigen::Isometry3d::Identity());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pattern: 100 x 80"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace inspect3d::sim
