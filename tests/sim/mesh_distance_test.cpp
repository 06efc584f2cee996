#include "inspect3d/sim/mesh_distance.hpp"

#include <gtest/gtest.h>

#include <random>

#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/scene.hpp"

namespace inspect3d::sim {
namespace {

// A closed axis-aligned box of half size h, 12 CCW-outside triangles.
TriangleMesh box(double h) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1 ? h : -h), (i & 2 ? h : -h), (i & 4 ? h : -h));
  const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                       {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : f) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

// Brute force over every triangle is the oracle for the distance.
double brute_distance(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const auto& t : m.triangles) {
    const auto c =
        closest_on_triangle(p, m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(),
                            m.vertices[t[2]].cast<double>());
    best = std::min(best, (c.point - p).norm());
  }
  return best;
}

// Exact signed distance to an axis-aligned box (the analytic oracle for sign and value).
double box_sdf(const Eigen::Vector3d& p, double h) {
  const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(h);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

TEST(MeshDistance, BoxMatchesAnalyticSignedDistanceNearEdgesAndCorners) {
  const TriangleMesh m = box(5.0);
  const MeshDistance md(m);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-6.0, 6.0);
  for (int i = 0; i < 3000; ++i) {
    Eigen::Vector3d p(u(rng), u(rng), u(rng));
    if (i % 3 == 0)
      p = p.cwiseSign() * 5.0 + 0.05 * Eigen::Vector3d(u(rng), u(rng), u(rng));  // corners
    const ClosestPoint c = md.closest(p);
    ASSERT_TRUE(c.found());
    EXPECT_NEAR(c.signed_distance, box_sdf(p, 5.0), 1e-9) << p.transpose();
  }
}

TEST(MeshDistance, SphereMatchesBruteForceAndRespectsMaxDistance) {
  Scene unit;
  unit.spheres.push_back({"s", Eigen::Vector3d::Zero(), 1.0, {}});
  const TriangleMesh m = unit.merged_mesh(3);  // icosphere inscribed in r = 1
  const MeshDistance md(m);
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(g(rng), g(rng), g(rng));
    const ClosestPoint c = md.closest(p);
    EXPECT_NEAR(c.distance, brute_distance(m, p), 1e-12);
    // The icosphere lies between its inradius (> 0.95 at 3 subdivisions) and r = 1.
    if (p.norm() > 1.0) {
      EXPECT_GT(c.signed_distance, 0.0) << p.norm();
    }
    if (p.norm() < 0.95) {
      EXPECT_LT(c.signed_distance, 0.0) << p.norm();
    }
  }
  EXPECT_FALSE(md.closest(Eigen::Vector3d(5, 0, 0), 1.0).found());
  EXPECT_TRUE(md.closest(Eigen::Vector3d(1.5, 0, 0), 1.0).found());
  EXPECT_FALSE(md.closest(Eigen::Vector3d(NAN, 0, 0)).found());
  EXPECT_THROW(MeshDistance(TriangleMesh{}), InputError);
}

}  // namespace
}  // namespace inspect3d::sim
