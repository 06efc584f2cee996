// Inputs ICP must report as untrustworthy (never Ok and silent), and bad inputs (InputError).
#include <gtest/gtest.h>

#include "inspect3d/core/error.hpp"
#include "inspect3d/register/icp.hpp"
#include "register/icp_fixtures.hpp"

namespace inspect3d::reg {
namespace {

using test::make_pose;

const Eigen::Isometry3d kSmall = make_pose({0.2, 0.1, 1.0}, 0.5, {0.3, -0.2, 0.25});

// Target and source both sampled (independently) on the same analytic surface; the source is
// moved by kSmall^-1 so a coarse pose would be off by kSmall.
RegistrationResult register_surface(const std::function<Eigen::Vector3d(double, double)>& point,
                                    const std::function<Eigen::Vector3d(double, double)>& normal,
                                    IcpMethod method) {
  const PointCloud target = test::sample_surface(30000, 1, point, normal);
  const PointCloud source =
      test::transformed(test::sample_surface(5000, 2, point, normal), kSmall.inverse());
  IcpParams p;
  p.method = method;
  return icp(source, target, Eigen::Isometry3d::Identity(), p);
}

class IcpDegenerate : public ::testing::TestWithParam<IcpMethod> {};

// A plane slides in x, y and turns about z: 3 unconstrained DoF.
TEST_P(IcpDegenerate, PlaneIsIllConditioned) {
  const auto r = register_surface(
      [](double u, double v) { return Eigen::Vector3d(40 * u - 20, 40 * v - 20, 0); },
      [](double, double) { return Eigen::Vector3d::UnitZ(); }, GetParam());
  EXPECT_EQ(r.status, RegistrationStatus::IllConditioned) << r.reason;
  EXPECT_LT(r.condition_ratio, 1e-6);  // analytic normals: the sliding eigenvalues are ~0
  EXPECT_NE(r.reason.find("eigenvalue ratio"), std::string::npos);
}

// A cylinder slides along and turns about its axis: 2 unconstrained DoF.
TEST_P(IcpDegenerate, CylinderIsIllConditioned) {
  const double R = 10;
  const auto r = register_surface(
      [R](double u, double v) {
        const double a = 2 * M_PI * u;
        return Eigen::Vector3d(R * std::cos(a), R * std::sin(a), 40 * v - 20);
      },
      [](double u, double) {
        const double a = 2 * M_PI * u;
        return Eigen::Vector3d(std::cos(a), std::sin(a), 0);
      },
      GetParam());
  EXPECT_EQ(r.status, RegistrationStatus::IllConditioned) << r.reason;
  EXPECT_LT(r.condition_ratio, 1e-6);
}

// A sphere (here a hemisphere seen from one side) turns about its centre: 3 unconstrained DoF.
TEST_P(IcpDegenerate, SphereIsIllConditioned) {
  const double R = 15;
  auto dir = [](double u, double v) {
    const double az = 2 * M_PI * u, el = std::asin(v);  // uniform on the upper hemisphere
    return Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  };
  const auto r = register_surface(
      [&](double u, double v) -> Eigen::Vector3d { return R * dir(u, v); }, dir, GetParam());
  EXPECT_EQ(r.status, RegistrationStatus::IllConditioned) << r.reason;
  // The lever arm uses the source point y, not its target match q (|y - q| ~ 0.1 mm sampling), so
  // (y - c) x n is ~0.1 / 15 instead of 0 and the ratio is ~(0.1 / 15)^2 ~ 4e-5, not ~0.
  EXPECT_LT(r.condition_ratio, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(AllMethods, IcpDegenerate,
                         ::testing::Values(IcpMethod::PointToPoint, IcpMethod::PointToPlane,
                                           IcpMethod::Gicp));

// Two patches 100 mm apart: nothing within the 2 mm gate -> Failed with a reason.
TEST(IcpStatus, ZeroOverlapFails) {
  const PointCloud target = test::bumpy_patch(20000, -20, 20, -20, 20, 1);
  const PointCloud source = test::bumpy_patch(5000, 80, 120, -20, 20, 2);
  const auto r = icp(source, target, Eigen::Isometry3d::Identity(), {});
  EXPECT_EQ(r.status, RegistrationStatus::Failed) << r.reason;
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.fitness, 0.0);
  EXPECT_NE(r.reason.find("source points"), std::string::npos);
}

// A source that overlaps the target on ~10 % of its area -> LowOverlap (fitness ~0.1 < 0.3).
TEST(IcpStatus, SmallOverlapIsLowOverlap) {
  const PointCloud target = test::bumpy_patch(20000, -20, 20, -20, 20, 1);
  const PointCloud source = test::bumpy_patch(5000, 16, 56, -20, 20, 2);  // x in [16, 20] overlaps
  const auto r = icp(source, target, Eigen::Isometry3d::Identity(), {});
  EXPECT_EQ(r.status, RegistrationStatus::LowOverlap) << r.reason;
  // At most the 4 of 40 mm of x that overlap (ICP may slide the strip a little off).
  EXPECT_GT(r.fitness, 0.0);
  EXPECT_LT(r.fitness, 0.12);
  EXPECT_NE(r.reason.find("overlap"), std::string::npos);
}

// Noise far above the scan noise -> HighResidual.
TEST(IcpStatus, NoisySourceIsHighResidual) {
  // Dense target (0.13 mm spacing) so the 0.15 mm gate keeps most pairs of a noisy source.
  const PointCloud target = test::bumpy_patch(100000, -20, 20, -20, 20, 1);
  PointCloud source = test::bumpy_patch(5000, -15, 15, -15, 15, 2);
  test::add_noise(source, 0.05, 3);  // 50 um per axis: point-to-plane RMSE ~50 um
  IcpParams p;
  p.max_rmse_mm = 0.03;
  const auto r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  EXPECT_EQ(r.status, RegistrationStatus::HighResidual) << r.reason;
  EXPECT_GT(r.inlier_rmse_mm, 0.03);
}

PointCloud two_points() {
  PointCloud c;
  c.resize(2);
  c.positions[0] = Eigen::Vector3f(0, 0, 0);
  c.positions[1] = Eigen::Vector3f(1, 2, 3);
  return c;
}

void expect_input_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no InputError (expected one mentioning '" << needle << "')";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(IcpInput, BadCloudsAreInputErrors) {
  const PointCloud good = test::bumpy_patch(2000, -20, 20, -20, 20, 1);
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  PointCloud empty;
  expect_input_error([&] { (void)icp(empty, good, I); }, "source cloud is empty");
  expect_input_error([&] { (void)icp(good, empty, I); }, "target cloud is empty");
  PointCloud one;
  one.resize(1);
  expect_input_error([&] { (void)icp(one, good, I); }, "only one usable point");
  PointCloud nan = two_points();
  for (auto& p : nan.positions) p = Eigen::Vector3f::Constant(NAN);
  expect_input_error([&] { (void)icp(nan, good, I); }, "no usable point");
  PointCloud same = two_points();
  same.positions[1] = same.positions[0];
  expect_input_error([&] { (void)icp(good, same, I); }, "coincide");
  PointCloud far = good;
  far.origin.x() = INFINITY;
  expect_input_error([&] { (void)icp(far, good, I); }, "origin is not finite");
}

TEST(IcpInput, UnitsHint) {
  const PointCloud mm = test::bumpy_patch(2000, -20, 20, -20, 20, 1);
  PointCloud metres = mm;
  for (auto& p : metres.positions) p /= 1000.0f;
  expect_input_error([&] { (void)icp(metres, mm, Eigen::Isometry3d::Identity()); },
                     "one may be in metres");
}

TEST(IcpInput, BadInitAndParams) {
  const PointCloud good = test::bumpy_patch(2000, -20, 20, -20, 20, 1);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = NAN;
  expect_input_error([&] { (void)icp(good, good, bad); }, "init_target_from_source");
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 2.0;
  expect_input_error([&] { (void)icp(good, good, scaled); }, "not a rotation");
  const Eigen::Isometry3d I = Eigen::Isometry3d::Identity();
  auto with = [&](auto edit, const std::string& needle) {
    IcpParams p;
    edit(p);
    expect_input_error([&] { (void)icp(good, good, I, p); }, needle);
  };
  with([](IcpParams& p) { p.max_distance_schedule_mm = {}; }, "max_distance_schedule_mm");
  with(
      [](IcpParams& p) {
        p.max_distance_schedule_mm = {1.0, NAN};
      },
      "max_distance_schedule_mm[1]");
  with([](IcpParams& p) { p.translation_tolerance_mm = -1; }, "translation_tolerance_mm");
  with([](IcpParams& p) { p.rotation_tolerance_rad = NAN; }, "rotation_tolerance_rad");
  with([](IcpParams& p) { p.kernel_scale_mm = -0.1; }, "kernel_scale_mm");
  with([](IcpParams& p) { p.max_iterations = 0; }, "max_iterations");
  with([](IcpParams& p) { p.min_fitness = 1.5; }, "min_fitness");
  with([](IcpParams& p) { p.max_rmse_mm = INFINITY; }, "max_rmse_mm");
  with([](IcpParams& p) { p.gicp_epsilon = 0; }, "gicp_epsilon");
}

}  // namespace
}  // namespace inspect3d::reg
