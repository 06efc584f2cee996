// SymmetryGroup: when two poses are twins under a part's symmetry, checked against poses built
// from known rotations.
#include "inspect3d/register/symmetry.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace inspect3d::reg {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

Eigen::Isometry3d about(const Eigen::Vector3d& point, const Eigen::Vector3d& dir, double rad) {
  return Eigen::Translation3d(point) * Eigen::AngleAxisd(rad, dir.normalized()) *
         Eigen::Translation3d(-point);
}

// A 4-fold part whose axis is parallel to z through (2, -1, 0) mm.
SymmetryGroup four_fold() {
  SymmetryGroup g;
  for (int k = 1; k < 4; ++k)
    g.motions.push_back(about({2, -1, 0}, Eigen::Vector3d::UnitZ(), k * std::numbers::pi / 2));
  return g;
}

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  a.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  a.translation() = Eigen::Vector3d(5, -3, 40);
  return a;
}

TEST(SymmetryGroup, TwinsUnderADiscreteGroupAreEquivalentAndOthersAreNot) {
  const SymmetryGroup g = four_fold();
  const Eigen::Isometry3d a = some_pose();
  const Eigen::Vector3d x(1, 1, 1);
  for (const Eigen::Isometry3d& s : g.motions) EXPECT_TRUE(g.equivalent(a, s * a, x, 1e-6, 1e-6));
  EXPECT_TRUE(g.equivalent(a, a, x, 1e-6, 1e-6));
  // 45 deg about the same axis is not a symmetry; nor is 90 deg about a parallel axis 1 mm away.
  EXPECT_FALSE(
      g.equivalent(a, about({2, -1, 0}, Eigen::Vector3d::UnitZ(), kDeg * 45) * a, x, kDeg, 0.1));
  EXPECT_FALSE(
      g.equivalent(a, about({3, -1, 0}, Eigen::Vector3d::UnitZ(), kDeg * 90) * a, x, kDeg, 0.1));
  // A twin with a small extra error: equivalent within tolerances above it, not below.
  const Eigen::Isometry3d off = about({0, 0, 0}, Eigen::Vector3d::UnitX(), 0.2 * kDeg);
  const Eigen::Isometry3d b = off * g.motions[1] * a;
  EXPECT_TRUE(g.equivalent(a, b, x, 0.3 * kDeg, 1.0));
  EXPECT_FALSE(g.equivalent(a, b, x, 0.1 * kDeg, 1.0));
  EXPECT_FALSE(SymmetryGroup{}.equivalent(a, g.motions[0] * a, x, kDeg, 0.1));
}

TEST(SymmetryGroup, SolidOfRevolutionAcceptsAnyTurnAboutItsAxisOnly) {
  SymmetryGroup g;
  g.continuous_axis = SymmetryAxis{{2, -1, 0}, Eigen::Vector3d(0, 0, 1)};
  const Eigen::Isometry3d a = some_pose();
  const Eigen::Vector3d x(1, 1, 1);
  for (double deg : {0.3, 17.0, 123.0, -80.0})
    EXPECT_TRUE(
        g.equivalent(a, about({2, -1, 5}, Eigen::Vector3d::UnitZ(), deg * kDeg) * a, x, 1e-6, 1e-6))
        << deg;
  EXPECT_FALSE(
      g.equivalent(a, about({2, -1, 5}, Eigen::Vector3d::UnitX(), 10 * kDeg) * a, x, kDeg, 0.1));
  EXPECT_FALSE(
      g.equivalent(a, about({4, -1, 5}, Eigen::Vector3d::UnitZ(), 10 * kDeg) * a, x, kDeg, 0.1));
}

TEST(SymmetryGroup, NearestTwinUndoesTheSymmetry) {
  const SymmetryGroup g = four_fold();
  const Eigen::Isometry3d truth = some_pose();
  const Eigen::Isometry3d small = about({0, 0, 0}, Eigen::Vector3d::UnitY(), 0.05 * kDeg);
  for (const Eigen::Isometry3d& s : g.motions) {
    const Eigen::Isometry3d t = g.nearest_twin(s * small * truth, truth);
    EXPECT_NEAR(Eigen::AngleAxisd(t.linear() * truth.linear().transpose()).angle(), 0.05 * kDeg,
                1e-9);
  }
  SymmetryGroup rev;
  rev.continuous_axis = SymmetryAxis{{2, -1, 0}, Eigen::Vector3d(0, 0, 1)};
  const Eigen::Isometry3d t =
      rev.nearest_twin(about({2, -1, 0}, Eigen::Vector3d::UnitZ(), 1.3) * truth, truth);
  EXPECT_LT((t.matrix() - truth.matrix()).norm(), 1e-9);
}

}  // namespace
}  // namespace inspect3d::reg
