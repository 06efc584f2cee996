// coarse_from_axes on a stepped shaft: a partial view, moved by a known pose, is laid back on
// the shaft by its axis and profile, right but for the turn about the axis (which it cannot see).
#include "inspect3d/register/coarse_axis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "inspect3d/core/error.hpp"

namespace inspect3d::reg {
namespace {

// Surface samples of a shaft along z: radius 10 mm for z in [0, 12], 6 mm for z in [12, 30],
// with its end faces and the shoulder between. Only points with x > -2 (what one side sees).
PointCloud stepped_shaft(bool one_side) {
  PointCloud c;
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto add = [&](const Eigen::Vector3d& p) {
    if (!one_side || p.x() > -2.0) c.positions.push_back(p.cast<float>());
  };
  for (int i = 0; i < 40000; ++i) {
    const double a = 2 * std::numbers::pi * u(rng);
    const Eigen::Vector3d dir(std::cos(a), std::sin(a), 0.0);
    const double z = 30.0 * u(rng);
    add((z < 12.0 ? 10.0 : 6.0) * dir + Eigen::Vector3d(0, 0, z));
    const double r = std::sqrt(u(rng));
    add(10.0 * r * dir);                                       // bottom face
    add((6.0 + 4.0 * r) * dir + Eigen::Vector3d(0, 0, 12.0));  // shoulder
    add(6.0 * r * dir + Eigen::Vector3d(0, 0, 30.0));          // top face
  }
  return c;
}

Eigen::Isometry3d some_pose() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() =
      Eigen::AngleAxisd(2.1, Eigen::Vector3d(0.3, -0.8, 0.5).normalized()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(40.0, -25.0, 12.0);
  return T;
}

// Points on the shaft's axis at heights z must come back onto the axis at the same height.
void expect_axis_restored(const Eigen::Isometry3d& target_from_source,
                          const Eigen::Isometry3d& source_from_target) {
  for (double z : {0.0, 15.0, 30.0}) {
    const Eigen::Vector3d p = target_from_source * (source_from_target * Eigen::Vector3d(0, 0, z));
    // Profile cells are 0.25 mm: the offset is found to about one cell.
    EXPECT_LT(p.head<2>().norm(), 1e-6) << "z " << z;
    EXPECT_NEAR(p.z(), z, 0.3);
  }
}

TEST(CoarseAxis, PartialViewOfAShaftIsLaidBackByItsAxisAndProfile) {
  const PointCloud target = stepped_shaft(false);
  const Eigen::Isometry3d moved = some_pose();  // source_from_target
  PointCloud source = stepped_shaft(true);
  for (Eigen::Vector3f& p : source.positions) p = (moved * p.cast<double>()).cast<float>();
  const SymmetryAxis target_axis{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
  // Either direction of the view's axis: the profile decides which end is which.
  for (double sign : {1.0, -1.0}) {
    const SymmetryAxis source_axis{moved * Eigen::Vector3d(0, 0, 7.0),
                                   sign * (moved.linear() * Eigen::Vector3d::UnitZ())};
    const AxisCoarseResult r = coarse_from_axes(source, source_axis, target, target_axis);
    ASSERT_EQ(r.registration.status, RegistrationStatus::Ok) << r.registration.reason;
    EXPECT_GT(r.best_score, 0.95);
    expect_axis_restored(r.registration.target_from_source, moved);
  }
}

TEST(CoarseAxis, AProfileThatFitsNowhereFailsAndBadInputThrows) {
  const PointCloud target = stepped_shaft(false);
  PointCloud wide;  // a ring of radius 20 mm: nowhere on the shaft
  for (int i = 0; i < 1000; ++i) {
    const double a = 2 * std::numbers::pi * i / 1000.0;
    wide.positions.emplace_back(20.0f * std::cos(a), 20.0f * std::sin(a), 5.0f);
  }
  const SymmetryAxis z{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ()};
  const AxisCoarseResult r = coarse_from_axes(wide, z, target, z);
  EXPECT_EQ(r.registration.status, RegistrationStatus::Failed);
  EXPECT_NE(r.registration.reason.find("profile"), std::string::npos);
  EXPECT_THROW((void)coarse_from_axes(PointCloud{}, z, target, z), InputError);
  const SymmetryAxis not_unit{Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 2)};
  EXPECT_THROW((void)coarse_from_axes(wide, not_unit, target, z), InputError);
  AxisCoarseParams bad;
  bad.bin_mm = 0;
  EXPECT_THROW((void)coarse_from_axes(wide, z, target, z, bad), InputError);
}

}  // namespace
}  // namespace inspect3d::reg
