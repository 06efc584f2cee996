// FPFH (Rusu 2009): pair features against analytic values, invariance to rigid motion, histogram
// normalization, and discrimination between surface types.
#include "inspect3d/register/fpfh.hpp"

#include <gtest/gtest.h>

#include <random>

#include "inspect3d/core/error.hpp"
#include "register/coarse_shapes.hpp"

namespace inspect3d::reg {
namespace {

// Two points of one plane with equal normals: the normal is orthogonal to the line (phi = 0),
// n2 has no component along v (alpha = 0) and theta = atan2(0, 1) = 0 (Rusu 2009 eq. (2)).
TEST(Fpfh, PairFeaturesOfCoplanarPoints) {
  const Eigen::Vector4f f = pair_features({0, 0, 0}, {0, 0, 1}, {3, 4, 0}, {0, 0, 1});
  EXPECT_NEAR(f[0], 0.0f, 1e-6f);
  EXPECT_NEAR(f[1], 0.0f, 1e-6f);
  EXPECT_NEAR(f[2], 0.0f, 1e-6f);
  EXPECT_NEAR(f[3], 5.0f, 1e-6f);
}

// Normal tilted by 30 deg about the connecting line's perpendicular: theta = +-30 deg exactly
// (the frame's w axis lies along the line), alpha = 0. 2.5e-4 rad: the polynomial atan2 bound
// (2.1e-4).
TEST(Fpfh, PairFeaturesOfTiltedNormal) {
  const float a = 30.0f * 3.14159265f / 180.0f;
  const Eigen::Vector4f f =
      pair_features({0, 0, 0}, {0, 0, 1}, {2, 0, 0}, {std::sin(a), 0, std::cos(a)});
  EXPECT_NEAR(std::abs(f[0]), a, 2.5e-4f);
  EXPECT_NEAR(f[1], 0.0f, 1e-6f);
  EXPECT_NEAR(f[3], 2.0f, 1e-6f);
}

// The source of the Darboux frame is chosen by the angles (eq. (1)), so the order of the pair
// does not matter.
TEST(Fpfh, PairFeaturesDoNotDependOnOrder) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g(0.0f, 1.0f);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector3f p1(g(rng), g(rng), g(rng)), p2(g(rng), g(rng), g(rng));
    const Eigen::Vector3f n1 = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3f n2 = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector4f a = pair_features(p1, n1, p2, n2), b = pair_features(p2, n2, p1, n1);
    EXPECT_LT((a - b).norm(), 1e-4f) << k;
  }
}

float l1(const FpfhDescriptor& a, const FpfhDescriptor& b) {
  float s = 0;
  for (int i = 0; i < 33; ++i) s += std::abs(a[i] - b[i]);
  return s;
}

// Each 11-bin sub-histogram of SPFH sums to 100 and so does the rescaled neighbour sum: 200 per
// sub-histogram for every point with neighbours. A rigid motion leaves the descriptors unchanged
// up to points that move across a bin border through float rounding (L1 over 600 per descriptor:
// < 1 on average).
TEST(Fpfh, NormalizedAndInvariantToRigidMotion) {
  const PointCloud cyl = test::sample_cylinder(20, 30, 3000, 0.0, 3);
  const FpfhParams p{8.0f, 100};
  const auto d = compute_fpfh(cyl, p);
  for (const auto& h : d) {
    for (int s = 0; s < 3; ++s) {
      float sum = 0;
      for (int b = 0; b < 11; ++b) sum += h[11 * s + b];
      EXPECT_NEAR(sum, 200.0f, 0.05f);
    }
  }
  std::mt19937 rng(2);
  const auto moved = compute_fpfh(test::transformed(cyl, test::random_pose(rng, 100)), p);
  double total = 0;
  for (size_t i = 0; i < d.size(); ++i) total += l1(d[i], moved[i]);
  EXPECT_LT(total / d.size(), 1.0);
}

// Flat points look alike and differ from points on the cylinder's side: the property matching
// relies on (margin: flat-vs-flat L1 ~0 against > 50 across surface types).
TEST(Fpfh, SeparatesPlaneFromCylinder) {
  const PointCloud cyl = test::sample_cylinder(10, 30, 6000, 0.0, 4);
  const auto d = compute_fpfh(cyl, {5.0f, 100});
  int cap = -1, cap2 = -1, side = -1;
  for (size_t i = 0; i < cyl.size(); ++i) {
    const Eigen::Vector3f& p = cyl.positions[i];
    const float r = p.head<2>().norm();
    if (cyl.normals[i].z() > 0.99f && r < 2.0f) (cap < 0 ? cap : cap2) = static_cast<int>(i);
    if (std::abs(cyl.normals[i].z()) < 0.01f && std::abs(p.z()) < 10.0f) side = static_cast<int>(i);
  }
  ASSERT_GE(cap2, 0);
  ASSERT_GE(side, 0);
  EXPECT_LT(l1(d[cap], d[cap2]), 5.0f);
  EXPECT_GT(l1(d[cap], d[side]), 50.0f);
}

TEST(Fpfh, BadInputThrows) {
  PointCloud c = test::sample_box({10, 10, 10}, 100, 0.0, 1);
  EXPECT_THROW((void)compute_fpfh(c, {0.0f, 100}), InputError);
  EXPECT_THROW((void)compute_fpfh(PointCloud{}, {5.0f, 100}), InputError);
  PointCloud no_normals = c;
  no_normals.normals.clear();
  EXPECT_THROW((void)compute_fpfh(no_normals, {5.0f, 100}), InputError);
  c.normals[3].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW((void)compute_fpfh(c, {5.0f, 100}), InputError);
}

}  // namespace
}  // namespace inspect3d::reg
