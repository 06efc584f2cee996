#include <gtest/gtest.h>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/cloud/ransac.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

enum Label : std::uint8_t { kTable, kBox, kFloor, kWall };

// A robot's view of a part on a table (z = 0, 100 x 100 mm): a 30 x 30 x 40 mm box on it, the
// floor 300 mm below (300 x 300 mm, the largest plane) and a wall behind (100 x 340 mm,
// vertical, from z = 60 up). Uniform density (1 point / mm^2), noise 0.02 mm, labels as truth.
PointCloud scene(std::vector<Label>& labels) {
  PointCloud c;
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 0.02f);
  const auto patch = [&](Label l, Eigen::Vector3f o, Eigen::Vector3f a, Eigen::Vector3f b) {
    const int n = static_cast<int>(a.norm() * b.norm());
    const Eigen::Vector3f nrm = a.cross(b).normalized();
    for (int i = 0; i < n; ++i) {
      c.positions.push_back(o + u(rng) * a + u(rng) * b + g(rng) * nrm);
      labels.push_back(l);
    }
  };
  patch(kTable, {-50, -50, 0}, {100, 0, 0}, {0, 100, 0});
  patch(kFloor, {-150, -150, -300}, {300, 0, 0}, {0, 300, 0});
  patch(kWall, {-50, 60, 60}, {100, 0, 0}, {0, 0, 340});
  patch(kBox, {-15, -15, 40}, {30, 0, 0}, {0, 30, 0});  // top face: a plane at height 40
  for (const auto& [o, a] : {std::pair<Eigen::Vector3f, Eigen::Vector3f>{{-15, -15, 0}, {30, 0, 0}},
                             {{-15, 15, 0}, {30, 0, 0}},
                             {{-15, -15, 0}, {0, 30, 0}},
                             {{15, -15, 0}, {0, 30, 0}}}) {
    patch(kBox, o, a, {0, 0, 40});
  }
  c.width = static_cast<int>(c.positions.size());
  return c;
}

const RansacParams kParams{.threshold_mm = 0.1, .max_iterations = 2000, .seed = 3};

HeightConstraint table_constraint(double world_height) {
  return {.up = Eigen::Vector3d::UnitZ(),
          .support_min_mm = world_height - 10.0,
          .support_max_mm = world_height + 10.0,
          .object_max_mm = 50.0};
}

// Plain RANSAC takes the largest plane (the floor); HC-RANSAC, told the support's direction and
// height, finds the table, and splits the box from the rest: the object is exactly the box
// points more than the threshold above the table (box-side points within 0.1 mm of z = 0 are
// table inliers), and floor and wall are removed.
TEST(HcRansac, FindsSupportAndObjectWhereLargerPlanesExist) {
  std::vector<Label> labels;
  const PointCloud c = scene(labels);
  const auto plain = ransac_plane(c, kParams);
  ASSERT_TRUE(plain.found);
  EXPECT_NEAR(std::abs(plain.model.d), 300.0, 1.0);  // the floor won
  const HcRansacResult r = hc_ransac(c, kParams, table_constraint(0.0));
  ASSERT_TRUE(r.support.found) << r.support.reason;
  EXPECT_GT(r.support.model.normal.z(), 0.9999);  // oriented along up
  EXPECT_NEAR(r.support.model.d, 0.0, 0.005);
  for (std::uint32_t i : r.support.inliers) {
    EXPECT_TRUE(labels[i] == kTable || (labels[i] == kBox && c.positions[i].z() < 0.2f)) << i;
  }
  std::vector<std::uint32_t> box;
  for (size_t i = 0; i < c.size(); ++i) {
    if (labels[i] == kBox && c.positions[i].z() > 0.1f)
      box.push_back(static_cast<std::uint32_t>(i));
  }
  // The box-side points within the noise band of the threshold may fall either way: compare
  // with slack of the ~20 points whose height lies within 3 sigma of 0.1 mm.
  size_t missing = 0;
  for (std::uint32_t i : box) missing += !std::binary_search(r.object.begin(), r.object.end(), i);
  EXPECT_LT(missing, 30u);
  for (std::uint32_t i : r.object) EXPECT_EQ(labels[i], kBox) << i;
  for (std::uint32_t i : r.removed) {
    EXPECT_TRUE(labels[i] == kFloor || labels[i] == kWall || labels[i] == kBox) << i;
  }
  EXPECT_EQ(r.support.inliers.size() + r.object.size() + r.removed.size(), c.size());
}

// The same scene 10 km away (origin 1e7 mm, support heights in world mm): the same split.
TEST(HcRansac, FarOriginSameSplit) {
  std::vector<Label> labels;
  const PointCloud c = scene(labels);
  PointCloud far = c;
  far.origin = Eigen::Vector3d(1e7, 1e7, 1e7);
  const HcRansacResult a = hc_ransac(c, kParams, table_constraint(0.0));
  const HcRansacResult b = hc_ransac(far, kParams, table_constraint(1e7));
  ASSERT_TRUE(a.support.found && b.support.found);
  EXPECT_EQ(a.support.inliers, b.support.inliers);
  EXPECT_EQ(a.object, b.object);
  // The same plane in world coordinates: equal normals, and the far origin lies where the near
  // one does relative to its plane (1e-6 mm: double rounding of 1e7 mm terms is ~2e-9 mm).
  EXPECT_LT((a.support.model.normal - b.support.model.normal).norm(), 1e-12);
  EXPECT_NEAR(b.support.model.signed_distance(far.origin),
              a.support.model.signed_distance(Eigen::Vector3d::Zero()), 1e-6);
}

// No admissible plane (the table height range misses every plane): found = false, a reason.
TEST(HcRansac, NoAdmissiblePlaneAndBadInput) {
  std::vector<Label> labels;
  const PointCloud c = scene(labels);
  const HcRansacResult r = hc_ransac(c, kParams, table_constraint(-150.0));
  EXPECT_FALSE(r.support.found);
  EXPECT_FALSE(r.support.reason.empty());
  EXPECT_THROW((void)hc_ransac(c, kParams, {.up = Eigen::Vector3d::Zero()}), InputError);
  EXPECT_THROW((void)hc_ransac(c, kParams, {.support_min_mm = 5.0, .support_max_mm = 1.0}),
               InputError);
}

}  // namespace
}  // namespace inspect3d::cloud
