// ICP with anchor pairs: a cylinder slides about its axis under point-to-plane ICP (ill
// conditioned); a few texture-like 3D pairs hold it.
#include <gtest/gtest.h>

#include <cmath>

#include "inspect3d/core/error.hpp"
#include "inspect3d/register/icp.hpp"

namespace inspect3d::reg {
namespace {

// Half a cylinder of radius 15 mm about z, 30 mm long, sampled every ~0.2 mm.
PointCloud half_cylinder(double phase) {
  PointCloud c;
  for (double z = -15; z <= 15; z += 0.2)
    for (double a = 0; a < M_PI; a += 0.2 / 15.0)
      c.positions.emplace_back(15 * std::cos(a + phase), 15 * std::sin(a + phase), z);
  c.width = static_cast<int>(c.positions.size());
  return c;
}

TEST(IcpAnchors, TexturePairsHoldTheDirectionTheSurfaceLeavesFree) {
  const PointCloud target = half_cylinder(0.0);
  // The source: the same surface sampled elsewhere, turned by 0.02 rad about the axis and
  // shifted; its true pose is that turn and shift undone.
  const Eigen::Isometry3d truth =
      Eigen::Translation3d(0.05, -0.03, 0.02) * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ());
  PointCloud source = half_cylinder(0.004);
  for (auto& p : source.positions) p = (truth.inverse() * p.cast<double>()).cast<float>();
  IcpAnchors anchors;
  for (int k = 0; k < 30; ++k) {  // printed marks on the part, seen in both views
    const double a = 0.1 + 0.1 * k, z = -12 + 0.8 * k;
    const Eigen::Vector3d q(15 * std::cos(a), 15 * std::sin(a), z);
    anchors.target.push_back(q);
    anchors.source.push_back(truth.inverse() * q);
  }
  IcpParams p;
  p.max_distance_schedule_mm = {1.0, 0.3};
  // As in registration and inspection: a subsample of the surface (there 20 k of ~300 k view
  // points and ~100 texture pairs; here 5 k of 35 k and 30 pairs).
  p.max_source_points = 5000;
  const RegistrationResult plain = icp(source, target, Eigen::Isometry3d::Identity(), p);
  EXPECT_EQ(plain.status, RegistrationStatus::IllConditioned) << plain.reason;
  const IcpTarget prepared(target);
  const RegistrationResult held = icp(source, prepared, Eigen::Isometry3d::Identity(), p, anchors);
  EXPECT_EQ(held.status, RegistrationStatus::Ok) << held.reason;
  // Exact pairs and a surface sampled 0.004 rad (60 um) apart: the pose to ~1e-5 rad / 2 um.
  EXPECT_LT(
      Eigen::AngleAxisd(held.target_from_source.linear() * truth.linear().transpose()).angle(),
      1e-4);
  EXPECT_LT((held.target_from_source.translation() - truth.translation()).norm(), 0.005);
  EXPECT_GT(held.condition_ratio, 10 * plain.condition_ratio);
}

TEST(IcpAnchors, BadAnchorsAreInputErrors) {
  const PointCloud c = half_cylinder(0.0);
  const IcpTarget t(c);
  IcpAnchors a;
  a.source.push_back(Eigen::Vector3d::Zero());
  EXPECT_THROW((void)icp(c, t, Eigen::Isometry3d::Identity(), {}, a), InputError);
  a.target.push_back(Eigen::Vector3d(NAN, 0, 0));
  EXPECT_THROW((void)icp(c, t, Eigen::Isometry3d::Identity(), {}, a), InputError);
  a.target.back() = Eigen::Vector3d::Zero();
  a.weight = -1;
  EXPECT_THROW((void)icp(c, t, Eigen::Isometry3d::Identity(), {}, a), InputError);
}

}  // namespace
}  // namespace inspect3d::reg
