// remove_edge_points: points next to a depth step or a missing pixel go, the rest stay.
#include "inspect3d/cloud/edges.hpp"

#include <gtest/gtest.h>

#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

// A 40 x 30 grid at 0.1 mm spacing: left half at z = 0, right half (x >= 20) raised by 2 mm, and
// one missing pixel at (8, 15).
PointCloud step_grid() {
  PointCloud c;
  c.resize_organized(40, 30);
  c.valid.assign(c.size(), 1);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      c.positions[static_cast<size_t>(y) * 40 + x] =
          Eigen::Vector3f(0.1f * x, 0.1f * y, x >= 20 ? 2.0f : 0.0f);
  c.valid[15 * 40 + 8] = 0;
  return c;
}

TEST(EdgePoints, StepAndHoleNeighboursAreMarkedWithinTheMargin) {
  PointCloud c = step_grid();
  EdgeParams p;
  p.margin_px = 2;
  const size_t marked = remove_edge_points(c, p);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const size_t i = static_cast<size_t>(y) * 40 + x;
      // Step seeds at x = 19 and 20 grow to x = 17..22; the hole's neighbours (Chebyshev 1)
      // grow by 2 more: within Chebyshev 3 of (8, 15).
      const bool near_step = x >= 17 && x <= 22;
      const bool near_hole = std::abs(x - 8) <= 3 && std::abs(y - 15) <= 3;
      if (x == 8 && y == 15) continue;
      if (near_step) {
        EXPECT_EQ(c.valid[i], 0) << x << "," << y;
      } else if (!near_hole) {
        EXPECT_EQ(c.valid[i], 1) << x << "," << y;
      }
    }
  EXPECT_GE(marked, 6u * 30u);
  // The grid's own border is not an edge: a full flat grid keeps every point.
  PointCloud flat = step_grid();
  for (auto& q : flat.positions) q.z() = 0;
  flat.valid.assign(flat.size(), 1);
  EXPECT_EQ(remove_edge_points(flat, p), 0u);
}

TEST(EdgePoints, UnorganizedCloudsAndBadParams) {
  PointCloud u;
  u.resize(10);
  EXPECT_EQ(remove_edge_points(u), 0u);
  PointCloud c = step_grid();
  EXPECT_THROW((void)remove_edge_points(c, {.margin_px = -1}), InputError);
  EXPECT_THROW((void)remove_edge_points(c, {.margin_px = 2, .jump_factor = 1.0}), InputError);
  EdgeParams none;
  none.margin_px = 0;  // seeds only
  PointCloud d = step_grid();
  EXPECT_EQ(remove_edge_points(d, none), 2u * 30u + 4u);  // step columns 19, 20 + hole's 4
}

}  // namespace
}  // namespace inspect3d::cloud
