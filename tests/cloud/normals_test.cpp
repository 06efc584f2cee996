#include "inspect3d/cloud/normals.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "cloud/synthetic_clouds.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/pcd.hpp"

namespace inspect3d::cloud {
namespace {

using test::angle_deg;

// 5000 points on a 50 mm sphere: spacing ~2.5 mm, 16 neighbours span ~5 mm. A PCA plane of
// a spherical cap of radius a tilts from the true normal only through the asymmetry of the
// sample, O(a/R) ~ 0.1 rad at worst for very lopsided caps, in practice < 3 deg; the median is
// far below that. The sign must be exact: viewpoint at the centre -> normals point inwards.
TEST(Normals, UnorganizedSphereMatchesAnalyticNormals) {
  const Eigen::Vector3f centre(10, -20, 30);
  PointCloud c = test::sphere_points(5000, centre, 50.0f);
  NormalParams p;
  p.viewpoint = centre.cast<double>();
  estimate_normals(c, p);
  ASSERT_EQ(c.normals.size(), c.size());
  std::vector<double> err;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f inward = (centre - c.positions[i]).normalized();
    EXPECT_NEAR(c.normals[i].norm(), 1.0f, 1e-5f);
    err.push_back(angle_deg(c.normals[i], inward));
  }
  std::sort(err.begin(), err.end());
  EXPECT_LT(err[err.size() / 2], 1.0);
  EXPECT_LT(err.back(), 5.0);
  // Curvature (surface variation) of a cap of radius a on a sphere R is ~ a^2 / (R^2 * 8)-ish:
  // small but positive; a plane gives ~0 (tested below).
  const auto* k = c.scalar("curvature");
  ASSERT_NE(k, nullptr);
  EXPECT_GT(k->values[0], 0.0f);
  EXPECT_LT(k->values[0], 0.05f);
}

// Points on an exact plane: every PCA normal of 16 neighbours equals the plane normal to float
// precision (coordinates ~100 mm are stored with ~4e-6 mm rounding over ~5 mm neighbourhoods:
// ~1e-6 rad; 1e-2 deg = 1.7e-4 rad leaves room).
TEST(Normals, UnorganizedPlaneExact) {
  const Eigen::Vector3f n = Eigen::Vector3f(1, 2, 3).normalized();
  PointCloud c = test::plane_points(3000, {5, 5, 100}, n, 40.0f);
  NormalParams p;
  p.viewpoint = Eigen::Vector3d(0, 0, 1000);
  estimate_normals(c, p);
  for (size_t i = 0; i < c.size(); ++i) {
    EXPECT_LT(angle_deg(c.normals[i], n), 1e-2) << i;  // n points towards +z, as the viewpoint
    EXPECT_LT(c.scalar("curvature")->values[i], 1e-6f);
  }
}

// radius_mm limits the neighbourhood: 3000 points on 80^2 mm^2 leave ~1.5 others per 1 mm disk,
// so many points have fewer than 3 and get NaN. The others are near-degenerate triples whose
// float rounding (~4e-6 mm over widths down to ~0.01 mm) can tilt them by ~0.1 deg: 1 deg.
TEST(Normals, RadiusLimitsTheNeighbourhood) {
  const Eigen::Vector3f n = Eigen::Vector3f(1, 2, 3).normalized();
  PointCloud c = test::plane_points(3000, {5, 5, 100}, n, 40.0f);
  NormalParams p;
  p.radius_mm = 1.0f;
  p.viewpoint = Eigen::Vector3d(0, 0, 1000);
  estimate_normals(c, p);
  size_t finite = 0, nan = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c.normals[i].allFinite()) {
      ++nan;
      continue;
    }
    ++finite;
    EXPECT_LT(angle_deg(c.normals[i], n), 1.0) << i;
  }
  EXPECT_GT(finite, 100u);
  EXPECT_GT(nan, 100u);
}

// Organized range image of a sphere in front of a plane: the grid path must give the analytic
// sphere normal also at the silhouette, where the window straddles the 100 mm depth jump to
// the background (without the jump test those normals tilt by tens of degrees).
TEST(Normals, OrganizedSphereInFrontOfPlane) {
  const Eigen::Vector3d centre(0, 0, 300), wall_n(0, 0, 1);
  PointCloud c = test::range_image(160, 120, 200.0f, [&](const Eigen::Vector3d& ray) {
    const double t = test::ray_sphere(ray, centre, 60.0);
    return std::isfinite(t) ? t : test::ray_plane(ray, wall_n, 450.0);
  });
  estimate_normals(c, {});  // viewpoint = camera at the origin
  double worst_sphere = 0.0, worst_wall = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f p = c.positions[i];
    ASSERT_TRUE(c.normals[i].allFinite()) << i;
    if (p.z() < 440.0f) {
      const Eigen::Vector3f outward = (p - centre.cast<float>()).normalized();
      worst_sphere = std::max(worst_sphere, angle_deg(c.normals[i], outward));
    } else {
      worst_wall = std::max(worst_wall, angle_deg(c.normals[i], Eigen::Vector3f(0, 0, -1)));
    }
  }
  // A 5x5 window on a sphere seen at grazing angles: the PCA plane of a curved patch stays
  // within a few degrees; the wall is exact.
  EXPECT_LT(worst_sphere, 8.0);
  EXPECT_LT(worst_wall, 1e-2);
  // Without the depth-jump test the silhouette normals mix in the wall and tilt badly.
  PointCloud mixed = c;
  NormalParams no_jump;
  no_jump.max_depth_jump_mm = 1e6f;
  estimate_normals(mixed, no_jump);
  double worst_mixed = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3f p = c.positions[i];
    if (p.z() >= 440.0f) continue;
    const Eigen::Vector3f outward = (p - centre.cast<float>()).normalized();
    worst_mixed = std::max(worst_mixed, angle_deg(mixed.normals[i], outward));
  }
  EXPECT_GT(worst_mixed, 20.0);
  // The same cloud through the kd-tree path agrees on the wall, far from the silhouette.
  PointCloud u = c;
  NormalParams tree;
  tree.use_grid = false;
  estimate_normals(u, tree);
  EXPECT_LT(angle_deg(u.normals[5], Eigen::Vector3f(0, 0, -1)), 1e-2);
}

// An organized grid whose camera is unknown (a PLY from disk), moved so the camera is far from
// the origin: orienting towards the origin flips normals, the grid's handedness does not.
TEST(Normals, GridHandednessOrientsTowardsAnUnknownCamera) {
  const Eigen::Vector3d centre(0, 0, 300), wall_n(0, 0, 1);
  PointCloud c = test::range_image(160, 120, 200.0f, [&](const Eigen::Vector3d& ray) {
    const double t = test::ray_sphere(ray, centre, 60.0);
    return std::isfinite(t) ? t : test::ray_plane(ray, wall_n, 450.0);
  });
  // The camera (at the grid's origin) ends up at (-35, 0, -146) mm after this motion, as in
  // the default rig, with the sphere's centre near the world origin.
  Eigen::Isometry3d world_from_cam = Eigen::Isometry3d::Identity();
  world_from_cam.linear() = Eigen::AngleAxisd(0.24, Eigen::Vector3d::UnitY()).toRotationMatrix();
  world_from_cam.translation() = -(world_from_cam.linear() * centre);
  for (auto& p : c.positions) p = (world_from_cam * p.cast<double>()).cast<float>();
  const Eigen::Vector3d camera = world_from_cam.translation();
  auto flipped = [&](const PointCloud& cloud) {  // normals pointing away from the camera
    int n = 0;
    for (size_t i = 0; i < cloud.size(); ++i)
      if (cloud.normals[i].allFinite() &&
          cloud.normals[i].cast<double>().dot(camera - cloud.positions[i].cast<double>()) < 0)
        ++n;
    return n;
  };
  PointCloud by_grid = c, by_origin = c;
  NormalParams grid;
  grid.orient_by_grid = true;  // viewpoint left at the (wrong) origin
  estimate_normals(by_grid, grid);
  estimate_normals(by_origin, {});
  EXPECT_EQ(flipped(by_grid), 0);
  EXPECT_GT(flipped(by_origin), 1000);  // the sphere's near side faces away from the origin
  // Where both agree on the side, they are the same normal.
  PointCloud by_camera = c;
  NormalParams cam;
  cam.viewpoint = camera;
  estimate_normals(by_camera, cam);
  for (size_t i = 0; i < c.size(); ++i) {
    if (by_camera.normals[i].allFinite()) {
      EXPECT_LT((by_grid.normals[i] - by_camera.normals[i]).norm(), 1e-5f) << i;
    }
  }
}

TEST(Normals, OrientationFollowsViewpoint) {
  PointCloud c = test::plane_points(500, {0, 0, 0}, {0, 0, 1}, 20.0f);
  NormalParams p;
  p.viewpoint = Eigen::Vector3d(0, 0, -500);
  estimate_normals(c, p);
  for (const auto& n : c.normals) EXPECT_NEAR(n.z(), -1.0f, 1e-5f);
  p.viewpoint = Eigen::Vector3d(3, 4, 500);
  estimate_normals(c, p);
  for (const auto& n : c.normals) EXPECT_NEAR(n.z(), 1.0f, 1e-5f);
}

// Invalid, non-finite and isolated points get NaN normals and curvature; the others are
// unaffected (the invalid point's position is garbage and must not be used as a neighbour).
TEST(Normals, InvalidAndIsolatedPointsGetNaN) {
  PointCloud c = test::plane_points(400, {0, 0, 0}, {0, 0, 1}, 10.0f);
  c.valid.assign(c.size(), 1);
  c.valid[7] = 0;
  c.positions[7] = {0, 0, 5};  // would tilt its neighbours if used
  c.positions[9] = {NAN, 0, 0};
  c.positions[11] = {1000, 1000, 1000};  // isolated
  NormalParams p;
  p.radius_mm = 50.0f;
  estimate_normals(c, p);
  for (size_t i : {7u, 9u, 11u}) {
    EXPECT_FALSE(c.normals[i].allFinite()) << i;
    EXPECT_TRUE(std::isnan(c.scalar("curvature")->values[i])) << i;
  }
  for (size_t i = 0; i < c.size(); ++i) {
    if (i == 7 || i == 9 || i == 11) continue;
    EXPECT_NEAR(std::abs(c.normals[i].z()), 1.0f, 1e-5f) << i;
  }
}

// 10 km from the world origin (origin = 1e7 mm, positions small): same normals as at the
// origin, bit for bit in orientation and within float rounding in direction.
TEST(Normals, FarFromOriginGivesSameResult) {
  PointCloud near = test::sphere_points(2000, {0, 0, 0}, 30.0f, 5);
  PointCloud far = near;
  const Eigen::Vector3d offset(1e7, -1e7, 1e7);
  far.origin = offset;
  NormalParams pn, pf;
  pn.viewpoint = Eigen::Vector3d(0, 0, 200);
  pf.viewpoint = offset + pn.viewpoint;
  estimate_normals(near, pn);
  estimate_normals(far, pf);
  for (size_t i = 0; i < near.size(); ++i) {
    EXPECT_LT((near.normals[i] - far.normals[i]).norm(), 1e-6f) << i;
  }
}

TEST(Normals, CovariancesMatchBruteForce) {
  PointCloud c = test::sphere_points(600, {1, 2, 3}, 20.0f, 9);
  c.valid.assign(c.size(), 1);
  c.valid[4] = 0;
  const KdTree tree(c.positions, c.valid);
  const auto cov = neighbourhood_covariances(c, tree, 10);
  EXPECT_FALSE(cov[4].allFinite());
  for (size_t i : {0u, 100u, 599u}) {
    std::vector<std::pair<double, size_t>> d;
    for (size_t j = 0; j < c.size(); ++j) {
      if (c.valid[j]) d.emplace_back((c.positions[j] - c.positions[i]).squaredNorm(), j);
    }
    std::sort(d.begin(), d.end());
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int j = 0; j < 10; ++j) mean += c.positions[d[j].second].cast<double>() / 10.0;
    Eigen::Matrix3d ref = Eigen::Matrix3d::Zero();
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d e = c.positions[d[j].second].cast<double>() - mean;
      ref += e * e.transpose() / 10.0;
    }
    EXPECT_LT((cov[i] - ref).norm(), 1e-9 * (1.0 + ref.norm())) << i;
  }
}

TEST(Normals, BadInputThrowsInputError) {
  PointCloud empty;
  EXPECT_THROW(estimate_normals(empty), InputError);
  PointCloud c = test::plane_points(50, {0, 0, 0}, {0, 0, 1}, 10.0f);
  NormalParams p;
  p.k = 2;
  EXPECT_THROW(estimate_normals(c, p), InputError);
  p = {};
  p.radius_mm = NAN;
  EXPECT_THROW(estimate_normals(c, p), InputError);
  p = {};
  p.viewpoint.x() = INFINITY;
  EXPECT_THROW(estimate_normals(c, p), InputError);
  c.valid.assign(3, 1);
  try {
    estimate_normals(c);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("valid has 3 entries for 50"), std::string::npos);
  }
}

}  // namespace
}  // namespace inspect3d::cloud

namespace inspect3d::cloud {
namespace {

// Real data (README 5a): bun0.pcd carries PCL-computed unit normals (parameters not documented).
// With k = 10 ours agree with every one of them, sign ignored, to < 0.02 deg (measured: median
// 6e-4, max 1.8e-2 deg; PCL accumulates its covariance in float, we in double): 0.1 deg.
TEST(Normals, AgreeWithPclNormalsOfBun0) {
  const std::filesystem::path file =
      std::filesystem::path(INSPECT3D_SHARED_DATA) / "clouds/pcl/bun0.pcd";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " not found";
  PointCloud c = read_pcd(file);
  ASSERT_TRUE(c.has_normals());
  const std::vector<Eigen::Vector3f> reference = c.normals;
  const std::vector<float> ref_curvature = c.scalar("curvature")->values;
  NormalParams p;
  p.k = 10;
  estimate_normals(c, p);
  std::vector<double> err;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.normals[i].allFinite()) err.push_back(test::angle_deg(c.normals[i], reference[i], true));
  }
  ASSERT_EQ(err.size(), c.size());
  std::sort(err.begin(), err.end());
  std::printf("bun0 normals vs PCL: median %.2e deg, p90 %.2e deg, max %.2e deg (k = 10)\n",
              err[err.size() / 2], err[err.size() * 9 / 10], err.back());
  EXPECT_LT(err.back(), 0.1);
  // PCL's "curvature" field is the same surface variation lambda0 / sum (values up to ~0.1).
  double worst = 0.0;
  for (size_t i = 0; i < c.size(); ++i) {
    worst = std::max(worst, std::abs(double(c.scalar("curvature")->values[i]) - ref_curvature[i]));
  }
  std::printf("bun0 curvature vs PCL: max abs difference %.2e\n", worst);
  EXPECT_LT(worst, 5e-4);  // measured 8e-5 (float vs double covariance in PCL vs here)
}

}  // namespace
}  // namespace inspect3d::cloud
