#include "inspect3d/cloud/transform.hpp"

#include <gtest/gtest.h>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(120, -35, 800);
  return t;
}

Eigen::Vector3d world(const PointCloud& c, size_t i) {
  return c.origin + c.positions[i].cast<double>();
}

// The analytic answer: each world point and normal moved by the isometry in double. Float
// offsets of ~50 mm carry ~4e-6 mm rounding: 1e-4 mm tolerance.
TEST(Transform, MovesPointsAndNormals) {
  PointCloud c = test::sphere_points(300, {1, 2, 3}, 40.0f);
  c.normals.resize(c.size());
  for (size_t i = 0; i < c.size(); ++i)
    c.normals[i] = (c.positions[i] - Eigen::Vector3f(1, 2, 3)).normalized();
  c.add_scalar("dev", 1.5f);
  const Eigen::Isometry3d b_from_a = some_pose();
  const PointCloud b = transformed(c, b_from_a);
  ASSERT_EQ(b.size(), c.size());
  EXPECT_EQ(b.scalar("dev")->values[7], 1.5f);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT((world(b, i) - b_from_a * world(c, i)).norm(), 1e-4);
    const Eigen::Vector3d n = b_from_a.linear() * c.normals[i].cast<double>();
    EXPECT_LT((b.normals[i].cast<double>() - n).norm(), 1e-6);
  }
}

// 10 km from the world origin: the output origin takes the translation, so positions stay
// small and the world points are exact to float rounding of the small offsets (1e-4 mm), which
// a naive float transform of 1e7 mm coordinates (ulp 1 mm) could never reach.
TEST(Transform, FarOriginStaysPrecise) {
  PointCloud c = test::sphere_points(200, {0, 0, 0}, 20.0f);
  c.origin = Eigen::Vector3d(1e7, 2e7, -1e7);
  const Eigen::Isometry3d b_from_a = some_pose();
  const PointCloud b = transformed(c, b_from_a);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT(b.positions[i].norm(), 20.01f);
    EXPECT_LT((world(b, i) - b_from_a * world(c, i)).norm(), 1e-4);
  }
}

// Brute force: a point is inside when all three box coordinates lie in [min, max].
TEST(Transform, CropBoxMatchesBruteForce) {
  PointCloud c = test::sphere_points(2000, {0, 0, 0}, 50.0f);
  c.origin = Eigen::Vector3d(5e6, 0, 0);
  c.valid.assign(c.size(), 1);
  c.valid[0] = 0;
  CropBox box;
  box.box_from_world = some_pose();
  box.min = box.box_from_world * c.origin + Eigen::Vector3d(-20, -30, -40);
  box.max = box.box_from_world * c.origin + Eigen::Vector3d(30, 20, 10);
  const auto idx = crop_box_indices(c, box);
  std::vector<std::uint32_t> brute;
  for (size_t i = 1; i < c.size(); ++i) {
    const Eigen::Vector3d q = box.box_from_world * world(c, i);
    if ((q.array() >= box.min.array()).all() && (q.array() <= box.max.array()).all()) {
      brute.push_back(static_cast<std::uint32_t>(i));
    }
  }
  EXPECT_EQ(idx, brute);
  EXPECT_GT(idx.size(), 10u);  // the box holds a patch of the sphere surface
  box.invert = true;
  EXPECT_EQ(crop_box(c, box).size() + idx.size(), c.size() - 1);  // the invalid point is dropped
}

// Two clouds 10 km from the world origin whose origins differ by 1 mm: merging re-expresses the
// second cloud's offsets (~10 mm) relative to the first origin in double, so every world point
// survives to float rounding of ~10 mm offsets (~1e-6 mm): 1e-5 mm.
TEST(Transform, MergeDifferentOrigins) {
  PointCloud a = test::sphere_points(100, {0, 0, 0}, 10.0f, 1);
  PointCloud b = test::sphere_points(150, {0, 0, 0}, 10.0f, 2);
  a.origin = Eigen::Vector3d(1e7, 1e7, 0);
  b.origin = a.origin + Eigen::Vector3d(1, 0, 0);
  a.add_scalar("t", 1.0f);
  b.add_scalar("t", 2.0f);
  b.add_scalar("only_b", 3.0f);
  b.valid.assign(b.size(), 1);
  b.valid[3] = 0;
  const std::vector<PointCloud> both{a, b};
  const PointCloud m = merge(both);
  ASSERT_EQ(m.size(), 249u);
  EXPECT_EQ(m.origin, a.origin);
  ASSERT_NE(m.scalar("t"), nullptr);
  EXPECT_EQ(m.scalar("only_b"), nullptr);
  EXPECT_EQ(m.scalar("t")->values[100], 2.0f);
  EXPECT_LT((world(m, 5) - world(a, 5)).norm(), 1e-5);
  EXPECT_LT((world(m, 100 + 4) - world(b, 5)).norm(), 1e-5);  // b's point 3 was dropped
}

// Centroid of points symmetric about a known centre, 10 km away: exact to double rounding of
// the float offsets' mean.
TEST(Transform, CentroidIsWorldAndDouble) {
  PointCloud c;
  c.positions = {{-1, 0, 0}, {1, 0, 0}, {0, -2, 0}, {0, 2, 0}, {0, 0, 7}};
  c.width = 5;
  c.valid = {1, 1, 1, 1, 0};
  c.origin = Eigen::Vector3d(1e7, -1e7, 3e6);
  EXPECT_LT((centroid(c) - c.origin).norm(), 1e-9);
  c.valid.assign(5, 0);
  EXPECT_THROW((void)centroid(c), InputError);
}

TEST(Transform, BadInputThrows) {
  PointCloud empty;
  EXPECT_THROW((void)transformed(empty, Eigen::Isometry3d::Identity()), InputError);
  EXPECT_THROW((void)merge(std::span<const PointCloud>()), InputError);
  PointCloud c = test::sphere_points(10, {0, 0, 0}, 1.0f);
  c.normals.resize(3);
  EXPECT_THROW((void)transformed(c, Eigen::Isometry3d::Identity()), InputError);
  c.normals.clear();
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  EXPECT_THROW((void)transformed(c, bad), InputError);
  const std::vector<std::uint32_t> idx{10};
  EXPECT_THROW((void)select(c, idx), InputError);
}

}  // namespace
}  // namespace inspect3d::cloud
