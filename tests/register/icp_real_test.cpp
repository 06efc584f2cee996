// ICP on real data: the bunny mesh (sampled), the small_gicp LiDAR pair, PCL's bun0 -> bun4 and
// the PCL grabber frames (loop consistency). Skips when the shared data is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "inspect3d/core/mesh_io.hpp"
#include "inspect3d/core/pcd.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/register/icp.hpp"
#include "register/icp_fixtures.hpp"

namespace inspect3d::reg {
namespace {

namespace fs = std::filesystem;
using test::make_pose;
using test::pose_error;

fs::path shared(const std::string& rel) { return fs::path(INSPECT3D_SHARED_DATA) / rel; }

#define REQUIRE_FILE(path) \
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << (path)

// metres -> mm (our units; float keeps 4 um at 42 m).
PointCloud in_mm(PointCloud c) {
  for (auto& p : c.positions) p *= 1000.0f;
  return c;
}

double degrees(double rad) { return rad * 180.0 / M_PI; }

TEST(IcpReal, BunnyViewWithNoiseAndOutliers) {
  const fs::path file = shared("meshes/stanford-bunny.obj");
  REQUIRE_FILE(file);
  TriangleMesh mesh = read_mesh(file);
  Eigen::Isometry3d scale = Eigen::Isometry3d::Identity();
  scale.linear() *= 250.0;  // 0.156 m -> ~39 mm, a part on an inspection table
  mesh.transform(scale);
  const PointCloud model = test::sample_mesh(mesh, 200000, 1);
  // A view: independent samples facing +z (what one camera sees), 30 um noise, 5 % outliers.
  const PointCloud all = test::sample_mesh(mesh, 60000, 2);
  PointCloud view;
  for (size_t i = 0; i < all.size(); ++i) {
    if (all.normals[i].z() > 0.2f) view.positions.push_back(all.positions[i]);
  }
  view.width = static_cast<int>(view.size());
  test::add_noise(view, 0.03, 3);
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(-20.f, 20.f);
  const size_t outliers = view.size() / 20;
  for (size_t i = 0; i < outliers; ++i) view.positions.emplace_back(u(rng), u(rng) + 25, u(rng));
  view.width = static_cast<int>(view.size());
  const Eigen::Isometry3d truth = make_pose({1, 2, -0.5}, 1.5, {0.7, -0.5, 0.4});
  const PointCloud source = test::transformed(view, truth.inverse());
  const IcpTarget target(model);
  for (auto method : {IcpMethod::PointToPlane, IcpMethod::Gicp, IcpMethod::PointToPoint}) {
    IcpParams p;
    p.method = method;
    p.kernel = RobustKernel::Tukey;
    // Point-to-point converges linearly (pairs slide along the surface): give it more steps.
    if (method == IcpMethod::PointToPoint) p.max_iterations = 400;
    const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
    const auto e = pose_error(truth, r.target_from_source);
    std::cout << "[bunny] " << to_string(method) << ": rotation error " << degrees(e.rotation_rad)
              << " deg, translation error " << e.translation_mm * 1e3 << " um, fitness "
              << r.fitness << ", rmse " << r.inlier_rmse_mm * 1e3 << " um, iterations "
              << r.iterations << ", " << to_string(r.status) << "\n";
    // The success criterion after ICP: < 0.05 deg and < 0.02 mm. ~20k pairs of 30 um
    // noise on a model sampled at ~0.1 mm reach a few um; point-to-point keeps a sampling bias.
    EXPECT_LT(degrees(e.rotation_rad), 0.05) << to_string(method);
    EXPECT_LT(e.translation_mm, 0.02) << to_string(method);
    EXPECT_EQ(r.status, RegistrationStatus::Ok) << r.reason;
  }
}

Eigen::Isometry3d read_matrix(const fs::path& file) {
  std::ifstream in(file);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  Eigen::Isometry3d T;
  T.matrix() = m;
  return T;
}

TEST(IcpReal, SmallGicpPairAgainstReference) {
  const fs::path dir = shared("clouds/small_gicp");
  REQUIRE_FILE(dir / "source.ply");
  const PointCloud source = in_mm(read_ply(dir / "source.ply").cloud);
  const IcpTarget target(in_mm(read_ply(dir / "target.ply").cloud));
  Eigen::Isometry3d reference = read_matrix(dir / "T_target_source.txt");
  reference.translation() *= 1000.0;
  for (auto method : {IcpMethod::Gicp, IcpMethod::PointToPlane}) {
    IcpParams p;
    p.method = method;
    p.kernel = RobustKernel::Huber;
    // LiDAR indoors, ~3.8 m median range, cm noise: gates of 2 m down to 0.25 m (small_gicp
    // uses 1 m on 0.25 m voxels), metre-scale thresholds.
    p.max_distance_schedule_mm = {2000, 1000, 500, 250};
    p.max_rmse_mm = 150;
    p.translation_tolerance_mm = 1e-2;  // 10 um: far below the cm noise of the scans
    p.rotation_tolerance_rad = 1e-6;
    p.max_iterations = 200;
    const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
    const auto e = pose_error(reference, r.target_from_source);
    std::cout << "[small_gicp] " << to_string(method) << " from identity: rotation "
              << degrees(e.rotation_rad) << " deg, translation " << e.translation_mm
              << " mm from T_target_source; fitness " << r.fitness << ", rmse " << r.inlier_rmse_mm
              << " mm, iterations " << r.iterations << ", " << to_string(r.status) << " "
              << r.reason << "\n";
    // small_gicp's own test bound (2.5 deg, 0.2 m) and its Python example's (0.05 rad, 0.05 m);
    // the reference is probably itself a converged registration, so we ask for the tighter one.
    EXPECT_LT(e.rotation_rad, 0.05);
    EXPECT_LT(e.translation_mm, 50.0);
  }
}

TEST(IcpReal, PclBun0ToBun4MatchesPclOutput) {
  const fs::path dir = shared("clouds/pcl");
  REQUIRE_FILE(dir / "bun0.pcd");
  PointCloud source = in_mm(read_pcd(dir / "bun0.pcd"));
  source.normals.clear();  // PCL's test is point-to-point on xyz
  const PointCloud target = in_mm(read_pcd(dir / "bun4.pcd"));
  IcpParams p;  // PCL's test: point-to-point, 50 iterations, max distance 0.05 m, eps 1e-8
  p.method = IcpMethod::PointToPoint;
  p.max_distance_schedule_mm = {50.0};
  p.max_iterations = 50;
  p.max_rmse_mm = 10;
  Eigen::Matrix<double, 3, 4> pcl;
  pcl << 0.8806, 0.0365, -0.4724, 0.03453, -0.02354, 0.9992, 0.03326, -0.001519, 0.4732, -0.01817,
      0.8808, 0.04116;
  const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  Eigen::Matrix<double, 3, 4> ours = r.target_from_source.matrix().topRows<3>();
  ours.col(3) /= 1000.0;  // back to metres, as PCL prints it
  std::cout << "[bun0->bun4] ours (m):\n"
            << ours << "\nmax |ours - PCL| = " << (ours - pcl).cwiseAbs().maxCoeff() << "; fitness "
            << r.fitness << ", iterations " << r.iterations << ", " << to_string(r.status) << " "
            << r.reason << "\n";
  // PCL's tolerance: 1e-3 per element, 1e-2 for (0,1). PCL's output, not ground truth.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(ours(i, j), pcl(i, j), (i == 0 && j == 1) ? 1e-2 : 1e-3) << i << "," << j;
    }
  }
}

TEST(IcpReal, PclGrabberFramesLoopConsistency) {
  const fs::path dir = shared("clouds/pcl/grabber_sequences/pcd");
  const std::vector<std::string> names = {"frame_20121214T142255.814212.pcd",
                                          "frame_20121214T142256.068683.pcd",
                                          "frame_20121214T142256.332395.pcd"};
  REQUIRE_FILE(dir / names[0]);
  std::vector<PointCloud> frames;
  for (const auto& n : names) frames.push_back(in_mm(read_pcd(dir / n)));
  std::vector<IcpTarget> targets;
  for (const auto& f : frames) targets.emplace_back(f);
  IcpParams p;  // RGB-D frames at ~1 m: mm noise, so metre-scale gates and residuals
  p.method = IcpMethod::PointToPlane;
  p.kernel = RobustKernel::Huber;
  p.max_distance_schedule_mm = {50, 20, 10, 5};
  p.max_source_points = 50000;
  p.max_rmse_mm = 5;
  p.translation_tolerance_mm = 1e-3;
  auto reg = [&](int from, int to) {
    const RegistrationResult r = icp(frames[from], targets[to], Eigen::Isometry3d::Identity(), p);
    const auto m = pose_error(Eigen::Isometry3d::Identity(), r.target_from_source);
    std::cout << "[grabber] " << to << "_from_" << from << ": motion " << degrees(m.rotation_rad)
              << " deg, " << m.translation_mm << " mm; fitness " << r.fitness << ", rmse "
              << r.inlier_rmse_mm << " mm, " << r.iterations << " iterations, "
              << to_string(r.status) << " " << r.reason << "\n";
    return r.target_from_source;
  };
  const Eigen::Isometry3d t10 = reg(0, 1), t21 = reg(1, 2), t20 = reg(0, 2);
  const auto loop = pose_error(t20, t21 * t10);
  std::cout << "[grabber] loop (2_from_0)^-1 * 2_from_1 * 1_from_0: " << degrees(loop.rotation_rad)
            << " deg, " << loop.translation_mm << " mm\n";
  // No ground truth; consecutive RGB-D frames with ~mm noise should close the loop to well under
  // a degree and a few mm when each registration is right.
  EXPECT_LT(degrees(loop.rotation_rad), 0.2);
  EXPECT_LT(loop.translation_mm, 3.0);
}

}  // namespace
}  // namespace inspect3d::reg
