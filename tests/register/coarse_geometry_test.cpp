// Geometry-only coarse registration (FPFH + RANSAC + symmetry check) against known transforms.
#include "inspect3d/register/coarse_geometry.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <limits>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/register/kabsch.hpp"
#include "register/coarse_shapes.hpp"

namespace inspect3d::reg {
namespace {

const TriangleMesh* bunny_mesh() {
  static const TriangleMesh mesh = [] {
    const std::filesystem::path p =
        std::filesystem::path(INSPECT3D_SHARED_DATA) / "meshes" / "stanford-bunny.obj";
    if (!std::filesystem::exists(p)) return TriangleMesh{};
    TriangleMesh m = read_mesh(p);
    Eigen::Isometry3d centre = Eigen::Isometry3d::Identity();
    centre.translation() = -m.bounds().center().cast<double>();
    m.transform(centre);
    return m;
  }();
  return mesh.empty() ? nullptr : &mesh;
}

// 4 mm voxels on the ~155 mm bunny: ~2-3 k samples, the size the speed goal is stated for.
GeometryCoarseParams bunny_params() {
  GeometryCoarseParams p;
  p.voxel_mm = 4.0f;
  return p;
}

struct PoseError {
  double rot_deg, trans_mm;
};

// Translation error measured at the source centroid (where it matters for ICP's start).
PoseError pose_error(const Eigen::Isometry3d& est, const Eigen::Isometry3d& truth,
                     const PointCloud& source) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : source.positions) c += p.cast<double>();
  c /= static_cast<double>(source.size());
  return {rotation_difference_rad(est, truth) * 180.0 / test::kPi, (est * c - truth * c).norm()};
}

// A view (points facing a random direction, 0.05 mm noise) onto the full model after a uniformly
// random rotation and +-50 mm offset. Success = within ICP's basin with margin: < 3 deg and
// < 4 mm (one voxel) at the centroid.
TEST(CoarseGeometry, BunnyViewToModelFromRandomRotations) {
  const TriangleMesh* mesh = bunny_mesh();
  if (!mesh) GTEST_SKIP() << "stanford-bunny.obj not in " << INSPECT3D_SHARED_DATA;
  const PointCloud model = test::sample_mesh(*mesh, 1000.0, 60000, 0.05, 1);
  std::mt19937 rng(42);
  const int trials = 30;
  int ok = 0, ok_but_wrong = 0, statuses[7] = {};
  for (int k = 0; k < trials; ++k) {
    const Eigen::Isometry3d model_from_view = test::random_pose(rng, 50.0);
    std::normal_distribution<float> g(0.0f, 1.0f);
    const Eigen::Vector3f dir = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    const PointCloud part = test::sample_mesh(*mesh, 1000.0, 60000, 0.05, 100 + k);
    const PointCloud view =
        test::transformed(test::facing(part, dir, 0.1f), model_from_view.inverse());
    const GeometryCoarseResult r = coarse_from_geometry(view, model, bunny_params());
    const PoseError e = pose_error(r.registration.target_from_source, model_from_view, view);
    const bool right = e.rot_deg < 3.0 && e.trans_mm < 4.0;
    ++statuses[static_cast<int>(r.registration.status)];
    if (r.registration.status == RegistrationStatus::Ok) (right ? ok : ok_but_wrong)++;
    if (k == 0) {
      std::printf(
          "bunny: %zu/%zu samples, %zu matches, %d draws, best %.3f second %.3f, %.1f ms "
          "(voxel %.1f fpfh %.1f match %.1f ransac %.1f refine %.1f)\n",
          r.source_samples, r.target_samples, r.feature_matches, r.registration.iterations,
          r.best_score, r.second_score, 1e3 * r.registration.seconds, r.stage_ms.downsample,
          r.stage_ms.fpfh, r.stage_ms.matching, r.stage_ms.ransac, r.stage_ms.refine);
    }
    if (!right || r.registration.status != RegistrationStatus::Ok) {
      std::printf("trial %d: %s (%s) rot %.2f deg trans %.2f mm best %.3f second %.3f\n", k,
                  to_string(r.registration.status), r.registration.reason.c_str(), e.rot_deg,
                  e.trans_mm, r.best_score, r.second_score);
    }
  }
  std::printf("bunny view->model: %d/%d Ok and right, %d Ok but wrong, %d ambiguous, %d failed\n",
              ok, trials, ok_but_wrong, statuses[int(RegistrationStatus::Ambiguous)],
              statuses[int(RegistrationStatus::Failed)]);
  EXPECT_GE(ok, trials * 9 / 10);
  EXPECT_EQ(ok_but_wrong, 0);  // a wrong pose must never be reported trustworthy
}

// Two partial views 40 deg apart (as consecutive hand-turned views: ~70 % shared surface) after
// a uniformly random rotation: view-to-view, not view-to-model. With ~30 % of each view unmatched
// the refined pose is looser: success = < 5 deg and < 5 mm, still well inside point-to-plane
// ICP's basin on a 150 mm part.
TEST(CoarseGeometry, BunnyViewToViewFromRandomRotations) {
  const TriangleMesh* mesh = bunny_mesh();
  if (!mesh) GTEST_SKIP();
  std::mt19937 rng(43);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const int trials = 30;
  int ok = 0, ok_but_wrong = 0;
  double max_rot = 0.0;
  for (int k = 0; k < trials; ++k) {
    const Eigen::Vector3f d1 = Eigen::Vector3f(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3f axis = d1.unitOrthogonal();
    const Eigen::Vector3f d2 = Eigen::AngleAxisf(40.0f * 3.14159265f / 180, axis) * d1;
    const Eigen::Isometry3d b_from_a = test::random_pose(rng, 50.0);
    const PointCloud a =
        test::facing(test::sample_mesh(*mesh, 1000.0, 60000, 0.05, 200 + k), d1, 0.1f);
    const PointCloud b = test::transformed(
        test::facing(test::sample_mesh(*mesh, 1000.0, 60000, 0.05, 300 + k), d2, 0.1f), b_from_a);
    const GeometryCoarseResult r = coarse_from_geometry(a, b, bunny_params());
    const PoseError e = pose_error(r.registration.target_from_source, b_from_a, a);
    const bool right = e.rot_deg < 5.0 && e.trans_mm < 5.0;
    max_rot = std::max(max_rot, right ? e.rot_deg : 0.0);
    if (r.registration.status == RegistrationStatus::Ok) (right ? ok : ok_but_wrong)++;
    if (!right || r.registration.status != RegistrationStatus::Ok) {
      std::printf("view pair %d: %s (%s) rot %.2f deg trans %.2f mm best %.3f second %.3f\n", k,
                  to_string(r.registration.status), r.registration.reason.c_str(), e.rot_deg,
                  e.trans_mm, r.best_score, r.second_score);
    }
  }
  std::printf(
      "bunny view->view (40 deg apart): %d/%d Ok and right (max %.2f deg), %d Ok but wrong\n", ok,
      trials, max_rot, ok_but_wrong);
  EXPECT_GE(ok, trials * 8 / 10);
  EXPECT_EQ(ok_but_wrong, 0);
}

TEST(CoarseGeometry, DeterministicGivenSeed) {
  const TriangleMesh* mesh = bunny_mesh();
  if (!mesh) GTEST_SKIP();
  std::mt19937 rng(5);
  const PointCloud model = test::sample_mesh(*mesh, 1000.0, 30000, 0.05, 1);
  const PointCloud view = test::transformed(test::sample_mesh(*mesh, 1000.0, 30000, 0.05, 2),
                                            test::random_pose(rng, 50.0));
  const auto a = coarse_from_geometry(view, model, bunny_params());
  const auto b = coarse_from_geometry(view, model, bunny_params());
  EXPECT_TRUE(a.registration.target_from_source.isApprox(b.registration.target_from_source, 0));
  EXPECT_EQ(a.registration.iterations, b.registration.iterations);
}

// A box 80 x 50 x 30 maps onto itself by three 180-degree turns: any pose is as good as three
// others, so the result must be Ambiguous, with a reason.
TEST(CoarseGeometry, BoxIsAmbiguous) {
  std::mt19937 rng(7);
  const Eigen::Vector3d h(40, 25, 15);
  for (int k = 0; k < 3; ++k) {
    const PointCloud a = test::sample_box(h, 20000, 0.05, 10 + k);
    const PointCloud b =
        test::transformed(test::sample_box(h, 20000, 0.05, 20 + k), test::random_pose(rng, 50));
    GeometryCoarseParams p;
    p.voxel_mm = 2.5f;
    const auto r = coarse_from_geometry(a, b, p);
    std::printf("box: %s, best %.3f second %.3f\n", to_string(r.registration.status), r.best_score,
                r.second_score);
    EXPECT_EQ(r.registration.status, RegistrationStatus::Ambiguous) << r.registration.reason;
    EXPECT_NE(r.registration.reason.find("second"), std::string::npos);
  }
}

TEST(CoarseGeometry, CylinderIsAmbiguous) {
  std::mt19937 rng(8);
  for (int k = 0; k < 3; ++k) {
    const PointCloud a = test::sample_cylinder(25, 40, 20000, 0.05, 30 + k);
    const PointCloud b = test::transformed(test::sample_cylinder(25, 40, 20000, 0.05, 40 + k),
                                           test::random_pose(rng, 50));
    GeometryCoarseParams p;
    p.voxel_mm = 2.5f;
    const auto r = coarse_from_geometry(a, b, p);
    std::printf("cylinder: %s, best %.3f second %.3f\n", to_string(r.registration.status),
                r.best_score, r.second_score);
    EXPECT_EQ(r.registration.status, RegistrationStatus::Ambiguous) << r.registration.reason;
  }
}

// Front and back halves of the bunny share no surface: whatever RANSAC finds overlaps little.
TEST(CoarseGeometry, ZeroOverlapFails) {
  const TriangleMesh* mesh = bunny_mesh();
  if (!mesh) GTEST_SKIP();
  const PointCloud part = test::sample_mesh(*mesh, 1000.0, 60000, 0.05, 3);
  const PointCloud front = test::facing(part, Eigen::Vector3f::UnitZ(), 0.3f);
  const PointCloud back = test::facing(part, -Eigen::Vector3f::UnitZ(), 0.3f);
  const auto r = coarse_from_geometry(front, back, bunny_params());
  std::printf("zero overlap: %s, best %.3f (%s)\n", to_string(r.registration.status), r.best_score,
              r.registration.reason.c_str());
  EXPECT_EQ(r.registration.status, RegistrationStatus::Failed);
  EXPECT_FALSE(r.registration.reason.empty());
}

TEST(CoarseGeometry, BadInputThrows) {
  const PointCloud box = test::sample_box({40, 25, 15}, 2000, 0.0, 1);
  GeometryCoarseParams p;
  p.voxel_mm = 2.5f;
  EXPECT_THROW((void)coarse_from_geometry(PointCloud{}, box, p), InputError);
  PointCloud no_normals = box;
  no_normals.normals.clear();
  EXPECT_THROW((void)coarse_from_geometry(box, no_normals, p), InputError);
  PointCloud nan = box;
  nan.positions[5].x() = std::numeric_limits<float>::quiet_NaN();
  EXPECT_THROW((void)coarse_from_geometry(nan, box, p), InputError);
  PointCloud all_nan_normals = box;
  for (auto& n : all_nan_normals.normals) n.setConstant(std::numeric_limits<float>::quiet_NaN());
  EXPECT_THROW((void)coarse_from_geometry(box, all_nan_normals, p), InputError);
  p.voxel_mm = 0.0f;
  EXPECT_THROW((void)coarse_from_geometry(box, box, p), InputError);
}

}  // namespace
}  // namespace inspect3d::reg
