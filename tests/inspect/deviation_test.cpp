// Deviation against analytic references: a box mesh (exact signed distance everywhere, also
// around edges and corners) and a dense cloud (brute-force nearest point).
#include "inspect3d/inspect/deviation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/primitives.hpp"

namespace inspect3d::inspect {
namespace {

// Signed distance to the axis-aligned box |x_i| <= h_i: outside the norm of the excess, inside
// minus the distance to the nearest face.
double box_sdf(const Eigen::Vector3d& p, const Eigen::Vector3d& h) {
  const Eigen::Vector3d q = p.cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

PointCloud cloud_of(const std::vector<Eigen::Vector3d>& pts, float sigma) {
  PointCloud c;
  c.resize(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) c.positions[i] = pts[i].cast<float>();
  c.add_scalar("uncertainty", sigma);
  return c;
}

TEST(Deviation, BoxMeshMatchesAnalyticSignedDistanceNearEdgesAndCorners) {
  const Eigen::Vector3d h(10, 6, 3);
  const Reference ref = Reference::from_mesh(sim::make_box(2 * h));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-1.5, 1.5);
  std::vector<Eigen::Vector3d> pts;
  // Around every corner and along every edge (where the closest face alone gives a wrong sign),
  // plus on-face points.
  for (int sx : {-1, 1})
    for (int sy : {-1, 1})
      for (int sz : {-1, 1})
        for (int k = 0; k < 40; ++k) {
          const Eigen::Vector3d corner(sx * h.x(), sy * h.y(), sz * h.z());
          pts.push_back(corner + Eigen::Vector3d(off(rng), off(rng), off(rng)));
          pts.push_back(
              Eigen::Vector3d(off(rng) * 4, sy * h.y() + off(rng), sz * h.z() + off(rng)));
        }
  pts.push_back({0, 0, 3.0});  // exactly on the top face
  DeviationParams p;
  p.reference_sigma_mm = 0.003;
  const DeviationResult r = compute_deviation(cloud_of(pts, 0.004f), ref, p);
  for (size_t i = 0; i < pts.size(); ++i) {
    const double truth = box_sdf(pts[i].cast<float>().cast<double>(), h);
    if (std::abs(truth) > p.max_distance_mm) {
      EXPECT_TRUE(std::isnan(r.deviation[i])) << i;
      continue;
    }
    // float storage of the deviation: 1e-6 relative of <= 2 mm, well under 1 um.
    ASSERT_NEAR(r.deviation[i], truth, 1e-6) << pts[i].transpose();
    EXPECT_NEAR(r.sigma[i], 0.005, 1e-7);  // sqrt(4^2 + 3^2) um
    EXPECT_NEAR((r.closest[i] - pts[i]).norm(), std::abs(truth), 1e-5);
    EXPECT_NE(r.closest_index[i], kNoReference);
  }
  ASSERT_NE(r.cloud.scalar("deviation"), nullptr);
  ASSERT_NE(r.cloud.scalar("deviation_sigma"), nullptr);
  EXPECT_EQ(r.cloud.scalar("deviation")->values.size(), pts.size());
}

TEST(Deviation, CloudReferenceIsTheBruteForceNearestPointSignedByItsNormal) {
  // Reference: points on the unit-ish sphere r = 10 with outward normals, far from the origin
  // (exercises the double origin).
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  PointCloud ref;
  ref.origin = {1.0e4, -2.0e4, 500.0};
  std::vector<Eigen::Vector3d> ref_world;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    ref.positions.push_back((10.0 * n).cast<float>());
    ref.normals.push_back(n.cast<float>());
    ref_world.push_back(ref.origin + ref.positions.back().cast<double>());
  }
  ref.width = static_cast<int>(ref.positions.size());
  std::vector<Eigen::Vector3d> scan_pts;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    scan_pts.push_back((10.0 + 0.3 * g(rng)) * n);
  }
  PointCloud scan = cloud_of(scan_pts, 0.01f);
  scan.origin = ref.origin;
  const DeviationResult r = compute_deviation(scan, Reference::from_cloud(ref), {});
  for (size_t i = 0; i < scan_pts.size(); ++i) {
    const Eigen::Vector3d p = scan.origin + scan.positions[i].cast<double>();
    size_t best = 0;
    for (size_t j = 1; j < ref_world.size(); ++j)
      if ((ref_world[j] - p).squaredNorm() < (ref_world[best] - p).squaredNorm()) best = j;
    const Eigen::Vector3d d = p - ref_world[best];
    const double truth = d.norm() * (d.dot(ref.normals[best].cast<double>()) < 0 ? -1 : 1);
    // Ties between two reference points at (nearly) the same distance may pick either index,
    // so the index is compared only through the distance (float kd-tree: ~1e-5 mm at 10 mm).
    ASSERT_NEAR(std::abs(r.deviation[i]), std::abs(truth), 2e-5) << i;
    if (std::abs(d.dot(ref.normals[best].cast<double>())) > 1e-3) {
      EXPECT_EQ(std::signbit(r.deviation[i]), std::signbit(truth)) << i;
    }
  }
  EXPECT_EQ(r.matched, scan_pts.size());
}

TEST(Deviation, InvalidPointsAndFarPointsGetNoDeviation) {
  const Reference ref = Reference::from_mesh(sim::make_box(Eigen::Vector3d(20, 20, 2)));
  PointCloud scan = cloud_of({{0, 0, 1.5}, {0, 0, 10.0}, {0, 0, 1.0}}, 0.01f);
  scan.valid = {1, 1, 0};
  const DeviationResult r = compute_deviation(scan, ref, {});
  EXPECT_NEAR(r.deviation[0], 0.5, 1e-6);
  EXPECT_TRUE(std::isnan(r.deviation[1]));  // 9 mm > max_distance_mm
  EXPECT_TRUE(std::isnan(r.deviation[2]));  // invalid
  EXPECT_EQ(r.matched, 1u);
}

TEST(Deviation, BadInputThrowsInputError) {
  const Reference ref = Reference::from_mesh(sim::make_box(Eigen::Vector3d(20, 20, 2)));
  const PointCloud ok = cloud_of({{0, 0, 1.5}}, 0.01f);
  EXPECT_THROW((void)compute_deviation(PointCloud{}, ref, {}), InputError);
  DeviationParams p;
  p.reference_sigma_mm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW((void)compute_deviation(ok, ref, p), InputError);
  p = {};
  p.max_distance_mm = 0.0;
  EXPECT_THROW((void)compute_deviation(ok, ref, p), InputError);
  PointCloud bad_field = ok;
  bad_field.scalar("uncertainty")->values.push_back(0.01f);
  EXPECT_THROW((void)compute_deviation(bad_field, ref, {}), InputError);
  PointCloud no_sigma = ok;
  no_sigma.scalars.clear();
  EXPECT_THROW((void)compute_deviation(no_sigma, ref, {}), InputError);  // unknown noise
  p = {};
  p.scan_sigma_mm = 0.02;
  EXPECT_NEAR(compute_deviation(no_sigma, ref, p).sigma[0], 0.02, 1e-7);
  PointCloud bad_valid = ok;
  bad_valid.valid = {1, 1};
  EXPECT_THROW((void)compute_deviation(bad_valid, ref, {}), InputError);
  EXPECT_THROW((void)Reference::from_mesh(TriangleMesh{}), InputError);
  EXPECT_THROW((void)Reference::from_cloud(PointCloud{}), InputError);
}

}  // namespace
}  // namespace inspect3d::inspect
