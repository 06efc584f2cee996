// closest_all in Z-order gives the same answers, in the caller's order, as one query per point,
// on a CAD part with big faces, slivers, thin walls and holes.
#include <gtest/gtest.h>

#include <random>

#include "inspect3d/sim/mesh_distance.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::sim {
namespace {

// Points near the surface as a scan has them (area-uniform samples moved +- 0.1 mm along the face
// normal), some farther away (up to 3 mm), in random order.
std::vector<Eigen::Vector3d> near_surface_points(const TriangleMesh& m, int n, unsigned seed) {
  std::vector<double> cumulative;
  double total = 0.0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative.push_back(total);
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < n; ++i) {
    const size_t f =
        static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), u(rng) * total) -
                            cumulative.begin());
    const auto& t = m.triangles[std::min(f, m.triangles.size() - 1)];
    const Eigen::Vector3d a = m.vertices[t[0]].cast<double>(), b = m.vertices[t[1]].cast<double>(),
                          c = m.vertices[t[2]].cast<double>();
    double s = u(rng), r = u(rng);
    if (s + r > 1.0) s = 1.0 - s, r = 1.0 - r;
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    const double off = i % 10 == 0 ? 3.0 * (2.0 * u(rng) - 1.0) : 0.1 * (2.0 * u(rng) - 1.0);
    pts.push_back(a + s * (b - a) + r * (c - a) + off * n);
  }
  return pts;
}

void expect_same(const ClosestPoint& got, const ClosestPoint& bvh, const Eigen::Vector3d& p) {
  ASSERT_EQ(got.found(), bvh.found()) << p.transpose();
  if (!bvh.found()) return;
  // The same query: bit-identical.
  EXPECT_EQ(got.distance, bvh.distance) << p.transpose();
  EXPECT_EQ(got.signed_distance, bvh.signed_distance) << p.transpose();
  EXPECT_EQ(got.triangle, bvh.triangle) << p.transpose();
}

TEST(MeshDistanceOrder, ClosestAllEqualsPointByPointInEitherOrder) {
  const TriangleMesh m = make_end_cover_scene({}).merged_mesh();
  const MeshDistance md(m);
  auto pts = near_surface_points(m, 30000, 21);
  pts[7] = Eigen::Vector3d(NAN, 0, 0);  // non-finite: not found
  for (const auto order : {MeshDistance::QueryOrder::ZOrder, MeshDistance::QueryOrder::AsGiven}) {
    const auto all = md.closest_all(pts, 1.0, order);
    ASSERT_EQ(all.size(), pts.size());
    size_t found = 0;
    for (size_t i = 0; i < pts.size(); ++i) {
      expect_same(all[i], md.closest(pts[i], 1.0), pts[i]);
      found += all[i].found();
      if (HasFailure()) return;
    }
    // 10 % of the points are up to 3 mm away: about a third of those beyond the 1 mm cut-off.
    EXPECT_GT(found, pts.size() * 85 / 100);
    EXPECT_LT(found, pts.size() * 99 / 100);
  }
}

}  // namespace
}  // namespace inspect3d::sim
