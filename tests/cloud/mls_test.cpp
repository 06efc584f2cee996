#include "inspect3d/cloud/mls.hpp"

#include <gtest/gtest.h>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cloud {
namespace {

const Eigen::Vector3f kCentre(5, -3, 200);
constexpr float kRadius = 30.0f;

// RMS of the distance to the analytic sphere.
double sphere_rms(const PointCloud& c) {
  double sq = 0.0;
  for (const auto& p : c.positions) {
    const double e = (p - kCentre).cast<double>().norm() - kRadius;
    sq += e * e;
  }
  return std::sqrt(sq / static_cast<double>(c.size()));
}

PointCloud noisy_sphere(size_t n, float sigma, unsigned seed) {
  PointCloud c = test::sphere_points(n, kCentre, kRadius, seed);
  std::mt19937 rng(seed + 100);
  std::normal_distribution<float> g(0.0f, sigma);
  for (auto& p : c.positions) p += g(rng) * (p - kCentre).normalized();
  return c;
}

// Noise sigma = 0.05 mm, ~30 neighbours in 3 mm: averaging over ~30 points reduces the noise
// by ~sqrt(30)/weights ~ 3x; require at least 2x. The quadratic follows the sphere's curvature.
TEST(Mls, SmoothingReducesNoiseOnSphere) {
  const PointCloud c = noisy_sphere(20000, 0.05f, 1);
  const double before = sphere_rms(c);
  const MlsResult r = mls_smooth(c, {.radius_mm = 3.0});
  ASSERT_EQ(r.cloud.size(), c.size());
  EXPECT_EQ(r.unfitted, 0u);
  EXPECT_NEAR(before, 0.05, 0.005);
  EXPECT_LT(sphere_rms(r.cloud), before / 2.0);
  // Normals of the fit vs the analytic normals, oriented to the viewpoint (the camera at 0):
  // only the outward normals facing it point to it; compare unsigned, within 3 deg.
  for (size_t i = 0; i < r.cloud.size(); i += 97) {
    const Eigen::Vector3f radial = r.cloud.positions[i] - kCentre;
    EXPECT_LT(test::angle_deg(r.cloud.normals[i], radial, true), 3.0) << i;
  }
}

// Noise-free sphere: a plane fit of a cap of radius a sits ~a^2 / (4 R) inside the sphere
// (weighted mean height of the cap), here ~0.05 mm; the quadratic removes that bias down to
// the quartic term ~a^4 / R^3 ~ 1e-3 mm.
TEST(Mls, QuadraticFollowsCurvaturePlaneDoesNot) {
  const PointCloud c = test::sphere_points(20000, kCentre, kRadius, 2);
  const MlsResult quad = mls_smooth(c, {.radius_mm = 3.0, .fit = MlsFit::kQuadratic});
  const MlsResult plane = mls_smooth(c, {.radius_mm = 3.0, .fit = MlsFit::kPlane});
  EXPECT_LT(sphere_rms(quad.cloud), 2e-3);
  EXPECT_GT(sphere_rms(plane.cloud), 1e-2);
}

// Up-sampling: 2000 sparse points (spacing ~2.4 mm) sampled on 1.2 mm disks of step 0.4 mm
// (29 samples each) all lie on the analytic sphere (quadratic fit over a 5 mm radius:
// quartic error ~ 5^4 / 30^3 ~ 0.02 mm near the disk rim).
TEST(Mls, UpsamplingSamplesTheSurface) {
  const PointCloud c = test::sphere_points(2000, kCentre, kRadius, 3);
  const MlsResult r =
      mls_smooth(c, {.radius_mm = 6.0, .upsampling_radius_mm = 1.2, .upsampling_step_mm = 0.4});
  EXPECT_EQ(r.cloud.size(), c.size() * 29);
  EXPECT_EQ(r.source.size(), r.cloud.size());
  EXPECT_EQ(r.source[28], 0u);
  EXPECT_LT(sphere_rms(r.cloud), 0.02);
}

// 10 km from the origin the fits see the same offsets: same points to float rounding.
TEST(Mls, FarOriginSameResult) {
  const PointCloud c = noisy_sphere(3000, 0.05f, 4);
  PointCloud far = c;
  far.origin = Eigen::Vector3d(-1e7, 1e7, 1e7);
  MlsParams p{.radius_mm = 5.0};
  const MlsResult a = mls_smooth(c, p);
  p.viewpoint = far.origin;
  const MlsResult b = mls_smooth(far, p);
  ASSERT_EQ(a.cloud.size(), b.cloud.size());
  for (size_t i = 0; i < a.cloud.size(); ++i) {
    EXPECT_LT((a.cloud.positions[i] - b.cloud.positions[i]).norm(), 1e-5f) << i;
  }
}

// Isolated points cannot be fitted: copied with a NaN normal and counted; invalid points skipped.
TEST(Mls, UnfittedAndInvalidPoints) {
  PointCloud c = test::sphere_points(10000, kCentre, kRadius, 5);  // ~25 neighbours in 3 mm
  c.positions[0] = {500, 500, 500};
  c.valid.assign(c.size(), 1);
  c.valid[1] = 0;
  c.add_scalar("id");
  for (size_t i = 0; i < c.size(); ++i) c.scalars[0].values[i] = static_cast<float>(i);
  const MlsResult r = mls_smooth(c, {.radius_mm = 3.0});
  ASSERT_EQ(r.cloud.size(), c.size() - 1);
  EXPECT_EQ(r.unfitted, 1u);
  EXPECT_EQ(r.cloud.positions[0], c.positions[0]);
  EXPECT_FALSE(r.cloud.normals[0].allFinite());
  EXPECT_EQ(r.cloud.scalars[0].values[1], 2.0f);  // attributes follow the source point
}

TEST(Mls, BadInputThrows) {
  PointCloud empty;
  EXPECT_THROW((void)mls_smooth(empty), InputError);
  const PointCloud c = test::sphere_points(100, kCentre, kRadius, 6);
  EXPECT_THROW((void)mls_smooth(c, {.radius_mm = 0.0}), InputError);
  EXPECT_THROW((void)mls_smooth(c, {.radius_mm = NAN}), InputError);
  EXPECT_THROW((void)mls_smooth(c, {.upsampling_radius_mm = 1.0}), InputError);  // no step
  EXPECT_THROW((void)mls_smooth(c, {.upsampling_radius_mm = 10.0, .upsampling_step_mm = 1e-3}),
               InputError);
}

}  // namespace
}  // namespace inspect3d::cloud
