#include "inspect3d/cloud/ransac.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/pcd.hpp"

namespace inspect3d::cloud {
namespace {

// Appends n uniform outliers in the cube [-s, s]^3 around `c`, with random unit normals when
// the cloud has normals.
void add_outliers(PointCloud& cloud, size_t n, const Eigen::Vector3f& c, float s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-s, s);
  for (size_t i = 0; i < n; ++i) {
    cloud.positions.push_back(c + Eigen::Vector3f(u(rng), u(rng), u(rng)));
    if (cloud.has_normals())
      cloud.normals.push_back(Eigen::Vector3f(u(rng), u(rng), u(rng)).normalized());
  }
  cloud.width = static_cast<int>(cloud.positions.size());
}

// 3000 points, noise 0.02 mm, plus 1000 outliers: the refit plane of ~3000 inliers has a
// normal error ~ sigma / (extent * sqrt(n)) ~ 1e-5 rad and offset error ~ sigma / sqrt(n) ~
// 4e-4 mm; 0.01 deg and 0.005 mm are safe bounds that still catch a wrong or unrefined fit.
TEST(Ransac, PlaneRecoversModel) {
  const Eigen::Vector3f n = Eigen::Vector3f(0.3f, -0.2f, 1.0f).normalized();
  PointCloud c = test::plane_points(3000, {10, 20, 300}, n, 40.0f, 0.02f, 1);
  add_outliers(c, 1000, {10, 20, 300}, 40.0f, 2);
  const auto r = ransac_plane(c, {.threshold_mm = 0.1});
  ASSERT_TRUE(r.found) << r.reason;
  Eigen::Vector3d nm = r.model.normal;
  const double sign = nm.dot(n.cast<double>()) < 0 ? -1.0 : 1.0;
  EXPECT_LT(test::angle_deg((sign * nm).cast<float>(), n), 0.01);
  EXPECT_NEAR(r.model.signed_distance(Eigen::Vector3d(10, 20, 300)), 0.0, 0.005);
  // ~all 3000 plane points (|noise| <= 5 sigma) plus the outliers that fall within 0.1 mm
  // (1000 * 0.2 / 80 ~ 2.5 expected).
  EXPECT_GE(r.inliers.size(), 2995u);
  EXPECT_LE(r.inliers.size(), 3015u);
  EXPECT_NEAR(r.rms_mm, 0.02, 0.003);
  EXPECT_TRUE(std::is_sorted(r.inliers.begin(), r.inliers.end()));
}

// Real data (README 5a): PCL's test expects > 2000 inliers at threshold 0.03 and
// (a/d, b/d, c/d) ~ (-0.8964, -0.5868, -1.208) within 0.1.
TEST(Ransac, PlaneOnPclSacPlaneTest) {
  const std::filesystem::path file =
      std::filesystem::path(INSPECT3D_SHARED_DATA) / "clouds/pcl/sac_plane_test.pcd";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found";
  const PointCloud c = read_pcd(file);
  const auto r = ransac_plane(c, {.threshold_mm = 0.03, .max_iterations = 1000, .seed = 7});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_GT(r.inliers.size(), 2000u);
  const Eigen::Vector3d abc_over_d = r.model.normal / r.model.d;
  EXPECT_NEAR(abc_over_d.x(), -0.8964, 0.1);
  EXPECT_NEAR(abc_over_d.y(), -0.5868, 0.1);
  EXPECT_NEAR(abc_over_d.z(), -1.208, 0.1);
  // PCL's test also projects inliers 20, 30, 50 on its plane (README 5a, [from source]), 1e-3.
  const std::pair<int, Eigen::Vector3d> projections[] = {{20, {1.1266, 0.0152, -0.0156}},
                                                         {30, {1.1843, -0.0635, -0.0201}},
                                                         {50, {1.0749, -0.0586, 0.0587}}};
  for (const auto& [k, expected] : projections) {
    const Eigen::Vector3d x = c.positions[r.inliers[k]].cast<double>();
    const Eigen::Vector3d on_plane = x - r.model.signed_distance(x) * r.model.normal;
    EXPECT_LT((on_plane - expected).norm(), 1e-3 * std::sqrt(3.0)) << k;
  }
  RecordProperty("inliers", static_cast<int>(r.inliers.size()));
  std::printf("sac_plane_test: %zu inliers, (a/d, b/d, c/d) = (%.4f, %.4f, %.4f), rms %.4f\n",
              r.inliers.size(), abc_over_d.x(), abc_over_d.y(), abc_over_d.z(), r.rms_mm);
}

// Sphere R = 25 mm, noise 0.02 mm, 30 % outliers: centre and radius to ~sigma / sqrt(n) ~ 5e-4;
// 0.005 mm bounds.
TEST(Ransac, SphereRecoversModel) {
  const Eigen::Vector3f centre(-40, 15, 250);
  PointCloud c = test::sphere_points(2000, centre, 25.0f, 3);
  std::mt19937 rng(4);
  std::normal_distribution<float> g(0.0f, 0.02f);
  for (auto& p : c.positions) p += g(rng) * (p - centre).normalized();
  add_outliers(c, 900, centre, 40.0f, 5);
  const auto r = ransac_sphere(c, {.threshold_mm = 0.1, .max_iterations = 5000});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT((r.model.centre - centre.cast<double>()).norm(), 0.005);
  EXPECT_NEAR(r.model.radius, 25.0, 0.005);
  EXPECT_GE(r.inliers.size(), 1995u);
  // A radius range that excludes 25 mm finds no sphere of that size.
  const auto none = ransac_sphere(c, {.threshold_mm = 0.1, .min_radius_mm = 30.0});
  EXPECT_FALSE(none.found && std::abs(none.model.radius - 25.0) < 1.0);
}

// Cylinder R = 15 mm on a tilted axis with analytic normals (noise 0.02 mm) and 30 % outliers
// with random normals. Axis to ~1e-4 rad, radius and axis position to ~1e-3 mm: bounds 0.05 deg,
// 0.01 mm.
TEST(Ransac, CylinderRecoversModel) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, 0.3).normalized(), base(5, -10, 200);
  const Eigen::Vector3d u = axis.unitOrthogonal(), v = axis.cross(u);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ang(0, 2 * M_PI), len(-40, 40);
  std::normal_distribution<double> g(0.0, 0.02);
  PointCloud c;
  c.normals.emplace_back();  // marks "has normals" for add_outliers; replaced below
  c.positions.emplace_back();
  for (int i = 0; i < 3000; ++i) {
    const double a = ang(rng);
    const Eigen::Vector3d radial = std::cos(a) * u + std::sin(a) * v;
    c.positions.push_back((base + len(rng) * axis + (15.0 + g(rng)) * radial).cast<float>());
    c.normals.push_back(radial.cast<float>());
  }
  c.positions.erase(c.positions.begin());
  c.normals.erase(c.normals.begin());
  add_outliers(c, 1300, base.cast<float>(), 40.0f, 7);
  const auto r = ransac_cylinder(
      c, {.threshold_mm = 0.1, .max_iterations = 2000, .normal_threshold_rad = 0.2});
  ASSERT_TRUE(r.found) << r.reason;
  EXPECT_LT(test::angle_deg(r.model.axis.cast<float>(), axis.cast<float>(), true), 0.05);
  EXPECT_NEAR(r.model.radius, 15.0, 0.01);
  const Eigen::Vector3d e = r.model.point - base;
  EXPECT_LT((e - e.dot(axis) * axis).norm(), 0.01);
  EXPECT_GE(r.inliers.size(), 2990u);
}

// 10 km away (origin 1e7 mm) and deterministic: same inliers; same world model shifted.
TEST(Ransac, FarOriginAndDeterminism) {
  PointCloud c = test::sphere_points(1500, {0, 0, 0}, 20.0f, 8);
  add_outliers(c, 500, {0, 0, 0}, 30.0f, 9);
  PointCloud far = c;
  far.origin = Eigen::Vector3d(1e7, -1e7, 1e7);
  const RansacParams p{.threshold_mm = 0.05, .seed = 42};
  const auto a = ransac_sphere(c, p), b = ransac_sphere(far, p), a2 = ransac_sphere(c, p);
  ASSERT_TRUE(a.found && b.found);
  EXPECT_EQ(a.inliers, a2.inliers);
  EXPECT_EQ(a.model.centre, a2.model.centre);
  EXPECT_EQ(a.inliers, b.inliers);
  EXPECT_LT((b.model.centre - far.origin - a.model.centre).norm(), 1e-6);
  EXPECT_NEAR(a.model.radius, b.model.radius, 1e-6);
  const auto pa = ransac_plane(c, p), pb = ransac_plane(far, p);
  EXPECT_EQ(pa.inliers, pb.inliers);
}

TEST(Ransac, TooFewPointsAndBadInput) {
  PointCloud two;
  two.positions = {{0, 0, 0}, {1, 0, 0}};
  two.width = 2;
  const auto r = ransac_plane(two);
  EXPECT_FALSE(r.found);
  EXPECT_NE(r.reason.find("2 usable points"), std::string::npos) << r.reason;
  PointCloud empty;
  EXPECT_THROW((void)ransac_plane(empty), InputError);
  EXPECT_THROW((void)ransac_plane(two, {.threshold_mm = 0.0}), InputError);
  EXPECT_THROW((void)ransac_plane(two, {.threshold_mm = NAN}), InputError);
  EXPECT_THROW((void)ransac_plane(two, {.confidence = 1.0}), InputError);
  EXPECT_THROW((void)ransac_sphere(two, {.min_radius_mm = 5.0, .max_radius_mm = 1.0}), InputError);
  EXPECT_THROW((void)ransac_cylinder(two, {.normal_threshold_rad = 0.1}),
               InputError);  // no normals
}

}  // namespace
}  // namespace inspect3d::cloud
