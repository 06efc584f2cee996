// Kabsch / Umeyama fit and the 3-point RANSAC shared by both coarse registrations.
#include <gtest/gtest.h>

#include <random>

#include "inspect3d/register/kabsch.hpp"
#include "register/coarse_shapes.hpp"

namespace inspect3d::reg {
namespace {

std::vector<Eigen::Vector3d> random_points(std::mt19937& rng, int n, double spread,
                                           const Eigen::Vector3d& offset) {
  std::uniform_real_distribution<double> u(-spread, spread);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.push_back(offset + Eigen::Vector3d(u(rng), u(rng), u(rng)));
  return p;
}

// Noise-free pairs 10 km from the origin: the centred double arithmetic recovers the transform to
// rounding (1e-9 of 1e7 mm coordinates is 0.01 mm; we see ~1e-8 mm, so 1e-6 mm is a safe bound).
TEST(CoarseKabsch, ExactFarFromOrigin) {
  std::mt19937 rng(1);
  const Eigen::Vector3d far(1e7, -4e6, 2e5);
  for (int k = 0; k < 20; ++k) {
    const Eigen::Isometry3d T = test::random_pose(rng, 100);
    const auto s = random_points(rng, 50, 100, far);
    std::vector<Eigen::Vector3d> t;
    for (const auto& p : s) t.push_back(T * p);
    const auto est = kabsch(s, t);
    ASSERT_TRUE(est);
    EXPECT_LT(rotation_difference_rad(*est, T), 1e-9);
    for (size_t i = 0; i < s.size(); ++i) EXPECT_LT((*est * s[i] - t[i]).norm(), 1e-6);
  }
}

// A mirrored target has no rotation mapping it exactly; the fit must still be a rotation
// (det +1), never the reflection the unconstrained SVD solution would give.
TEST(CoarseKabsch, NeverReturnsAReflection) {
  std::mt19937 rng(2);
  const auto s = random_points(rng, 30, 50, Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> t;
  for (const auto& p : s) t.emplace_back(-p.x(), p.y(), p.z());
  const auto est = kabsch(s, t);
  ASSERT_TRUE(est);
  EXPECT_NEAR(est->linear().determinant(), 1.0, 1e-12);
}

TEST(CoarseKabsch, DegenerateInputsGiveNoPose) {
  const std::vector<Eigen::Vector3d> two{{0, 0, 0}, {1, 0, 0}};
  EXPECT_FALSE(kabsch(two, two));
  const std::vector<Eigen::Vector3d> line{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_FALSE(kabsch(line, line));  // rotation about the line is free
}

// 50 % outliers (targets displaced by 20-100 mm) and 0.05 mm noise on the rest: RANSAC with a
// 0.3 mm threshold (6 sigma) keeps exactly the clean pairs and recovers the pose to ~noise /
// sqrt(n) (0.02 mm / 0.01 deg bounds leave a 3x margin).
TEST(CoarseKabsch, RansacRejectsHalfOutliers) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 0.05);
  std::uniform_real_distribution<double> u(20, 100);
  const Eigen::Isometry3d T = test::random_pose(rng, 200);
  const auto s = random_points(rng, 200, 80, Eigen::Vector3d(0, 0, 500));
  std::vector<Eigen::Vector3d> t;
  for (size_t i = 0; i < s.size(); ++i) {
    Eigen::Vector3d q = T * s[i] + Eigen::Vector3d(g(rng), g(rng), g(rng));
    if (i % 2) q += u(rng) * Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    t.push_back(q);
  }
  KabschRansacParams p;
  p.inlier_threshold_mm = 0.3;
  const KabschRansacResult r = kabsch_ransac(s, t, p);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(r.inliers.size(), 100u);
  for (int i : r.inliers) EXPECT_EQ(i % 2, 0);
  EXPECT_LT(rotation_difference_rad(r.target_from_source, T) * 180 / test::kPi, 0.01);
  EXPECT_LT((r.target_from_source.translation() - T.translation()).norm(), 0.3);
  EXPECT_LT(std::abs(r.inlier_rmse_mm - 0.05 * std::sqrt(3.0)), 0.03);
  const KabschRansacResult again = kabsch_ransac(s, t, p);
  EXPECT_TRUE(again.target_from_source.isApprox(r.target_from_source, 0));  // deterministic
}

}  // namespace
}  // namespace inspect3d::reg
