// ICP on a bumpy surface with known transforms: every method and kernel, outliers, far origin,
// thread-count independence.
#include "inspect3d/register/icp.hpp"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <tuple>

#include "register/icp_fixtures.hpp"

namespace inspect3d::reg {
namespace {

using test::bumpy_patch;
using test::make_pose;
using test::pose_error;

const Eigen::Isometry3d kTrue =
    make_pose({0.3, -0.5, 1.0}, 1.2, {0.6, -0.4, 0.5});  // 1.2 deg, 0.88 mm: a coarse pose's error

PointCloud target_patch() { return bumpy_patch(40000, -20, 20, -20, 20, 1); }

// Source = every 5th target point inside a sub-window, moved by kTrue^-1: the exact answer has
// zero residual for every method, so the recovered pose is limited only by convergence.
PointCloud exact_source(const PointCloud& target) {
  PointCloud in_window;
  for (size_t i = 0; i < target.size(); i += 5) {
    const auto& p = target.positions[i];
    if (p.x() > -14 && p.x() < 18 && p.y() > -17 && p.y() < 15) {
      in_window.positions.push_back(p);
      in_window.normals.push_back(target.normals[i]);
    }
  }
  in_window.width = static_cast<int>(in_window.size());
  return test::transformed(in_window, kTrue.inverse());
}

class IcpMethods : public ::testing::TestWithParam<std::tuple<IcpMethod, RobustKernel>> {};

TEST_P(IcpMethods, RecoversKnownTransformExactly) {
  const PointCloud target = target_patch();
  const PointCloud source = exact_source(target);
  IcpParams p;
  p.method = std::get<0>(GetParam());
  p.kernel = std::get<1>(GetParam());
  const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  const auto e = pose_error(kTrue, r.target_from_source);
  // Zero-residual problem: the pose is off only by what is left when the last step is below
  // 0.1 um / 1e-7 rad. Point-to-point converges linearly (sliding pairs), so allow 10x that.
  EXPECT_LT(e.translation_mm, 1e-3) << to_string(p.method) << " " << to_string(p.kernel);
  EXPECT_LT(e.rotation_rad, 1e-5);
  EXPECT_EQ(r.status, RegistrationStatus::Ok) << r.reason;
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.fitness, 1.0, 1e-9);  // every source point has its exact twin
  EXPECT_LT(r.inlier_rmse_mm, 1e-3);
  EXPECT_EQ(r.correspondences, source.size());
  EXPECT_GT(r.condition_ratio, p.min_condition_ratio);
  EXPECT_GT(r.information.determinant(), 0.0);
  EXPECT_TRUE(r.information.isApprox(r.information.transpose(), 1e-9));
}

INSTANTIATE_TEST_SUITE_P(
    AllMethodsAndKernels, IcpMethods,
    ::testing::Combine(::testing::Values(IcpMethod::PointToPoint, IcpMethod::PointToPlane,
                                         IcpMethod::Gicp),
                       ::testing::Values(RobustKernel::None, RobustKernel::Huber,
                                         RobustKernel::Tukey, RobustKernel::Cauchy)));

// Independently sampled, noisy source with 20 % outliers: the robust kernels and the final
// 0.15 mm gate keep the outliers from pulling the pose.
class IcpOutliers : public ::testing::TestWithParam<std::tuple<IcpMethod, RobustKernel>> {};

TEST_P(IcpOutliers, NoisyIndependentSamplesWithOutliers) {
  const PointCloud target = target_patch();
  PointCloud truth_frame = bumpy_patch(8000, -14, 18, -17, 15, 2);
  test::add_noise(truth_frame, 0.02, 3);  // 20 um: a good structured-light scan
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> ux(-14, 18), uy(-17, 15), uz(-5, 5);
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3f o(ux(rng), uy(rng), uz(rng));
    truth_frame.positions.push_back(o);
    truth_frame.normals.push_back(Eigen::Vector3f::UnitZ());
  }
  truth_frame.width = static_cast<int>(truth_frame.size());
  const PointCloud source = test::transformed(truth_frame, kTrue.inverse());
  IcpParams p;
  p.method = std::get<0>(GetParam());
  p.kernel = std::get<1>(GetParam());
  const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  const auto e = pose_error(kTrue, r.target_from_source);
  // Point-to-plane / GICP: 8000 pairs of 20 um noise give ~0.5 um per DoF; the target's 0.2 mm
  // sampling adds a curvature bias of ~kappa s^2 / 8 ~ 1 um. Point-to-point matches the nearest
  // sample, ~0.1 mm away on a 0.2 mm grid: its pose is biased by a fraction of that spacing.
  const bool p2p = p.method == IcpMethod::PointToPoint;
  const double tol = p2p ? 0.1 : 0.004;
  EXPECT_LT(e.translation_mm, tol) << to_string(p.method) << " " << to_string(p.kernel);
  EXPECT_LT(e.rotation_rad, p2p ? 5e-3 : tol / 20.0);  // 20 mm lever arm
  if (!p2p) {
    // 8000 of 10000 are surface points. The target is a Poisson sample of density 25 / mm^2, so
    // a point has its nearest target sample within the 0.15 mm gate with probability
    // 1 - exp(-25 pi 0.15^2) = 0.83: fitness ~0.8 * 0.83 = 0.66 (noise lowers it a little).
    EXPECT_NEAR(r.fitness, 0.65, 0.04);
    EXPECT_LT(r.inlier_rmse_mm, 0.03);  // point-to-plane residual of 20 um noise
  } else {
    EXPECT_GT(r.fitness, 0.5);  // the biased pose pushes some pairs past the gate
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllMethodsAndKernels, IcpOutliers,
    ::testing::Combine(::testing::Values(IcpMethod::PointToPoint, IcpMethod::PointToPlane,
                                         IcpMethod::Gicp),
                       ::testing::Values(RobustKernel::None, RobustKernel::Huber,
                                         RobustKernel::Tukey, RobustKernel::Cauchy)));

PointCloud with_origin(PointCloud c, const Eigen::Vector3d& origin) {
  c.origin = origin;
  return c;
}

// The same clouds 10 km from the world origin (site coordinates): the pose, brought back by
// conjugation with the offset, must agree with the one at the origin within 0.1 um.
TEST(Icp, TenKilometresFromOriginGivesTheSameResult) {
  const PointCloud target = target_patch();
  PointCloud source = bumpy_patch(8000, -14, 18, -17, 15, 2);
  test::add_noise(source, 0.02, 3);
  source = test::transformed(source, kTrue.inverse());
  for (auto method : {IcpMethod::PointToPlane, IcpMethod::Gicp, IcpMethod::PointToPoint}) {
    IcpParams p;
    p.method = method;
    const RegistrationResult near = icp(source, target, Eigen::Isometry3d::Identity(), p);
    const Eigen::Vector3d far_origin(1e7, -0.7e7, 0.3e7);
    const Eigen::Translation3d to_far(far_origin);
    const Eigen::Isometry3d init_far = to_far * Eigen::Isometry3d::Identity() * to_far.inverse();
    const RegistrationResult far =
        icp(with_origin(source, far_origin), with_origin(target, far_origin), init_far, p);
    const Eigen::Isometry3d back = to_far.inverse() * far.target_from_source * to_far;
    const auto e = pose_error(near.target_from_source, back);
    EXPECT_LT(e.translation_mm, 1e-4) << to_string(method);
    EXPECT_LT(e.rotation_rad, 1e-8);
    EXPECT_EQ(near.status, far.status);
    EXPECT_EQ(near.iterations, far.iterations);
    EXPECT_NEAR(near.inlier_rmse_mm, far.inlier_rmse_mm, 1e-6);
  }
}

// The target and source origins differ (each cloud keeps its own site origin).
TEST(Icp, DifferentOriginsOfSourceAndTarget) {
  const PointCloud target = target_patch();
  const PointCloud source = exact_source(target);
  const Eigen::Vector3d o_t(5e6, 2e6, -1e6), o_s(5e6 + 123.25, 2e6 - 50.5, -1e6 + 7.75);
  // source world = o_s + p; target world = o_t + q with q = kTrue p: target_from_source (world)
  // = Tr(o_t) kTrue Tr(-o_s).
  const Eigen::Isometry3d truth = Eigen::Translation3d(o_t) * kTrue * Eigen::Translation3d(-o_s);
  const Eigen::Isometry3d init =
      Eigen::Translation3d(o_t) * Eigen::Translation3d(-o_s) * Eigen::Isometry3d::Identity();
  const RegistrationResult r = icp(with_origin(source, o_s), with_origin(target, o_t), init, {});
  const Eigen::Isometry3d d = truth.inverse() * r.target_from_source;
  EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle(), 1e-5);
  // Error of the displacement at the source points (near o_s), not at the world origin.
  EXPECT_LT((r.target_from_source * o_s - truth * o_s).norm(), 1e-3);
  EXPECT_EQ(r.status, RegistrationStatus::Ok) << r.reason;
}

// Fixed blocks combined in order: one thread and two threads give bit-identical results.
TEST(Icp, ResultDoesNotDependOnThreadCount) {
  const PointCloud target = target_patch();
  PointCloud source = bumpy_patch(20000, -14, 18, -17, 15, 5);
  test::add_noise(source, 0.02, 6);
  source = test::transformed(source, kTrue.inverse());
  const IcpTarget prepared(target);
  auto run_with = [&](int threads) {
    tbb::task_arena arena(threads);
    RegistrationResult r;
    arena.execute([&] { r = icp(source, prepared, Eigen::Isometry3d::Identity(), {}); });
    return r;
  };
  const RegistrationResult one = run_with(1), two = run_with(2);
  EXPECT_EQ(one.target_from_source.matrix(), two.target_from_source.matrix());
  EXPECT_EQ(one.information, two.information);
  EXPECT_EQ(one.iterations, two.iterations);
}

// A prepared target reused for several sources gives what the one-shot form gives.
TEST(Icp, PreparedTargetMatchesOneShot) {
  const PointCloud target = target_patch();
  const IcpTarget prepared(target);
  EXPECT_EQ(prepared.size(), target.size());
  for (std::uint32_t seed : {7u, 8u}) {
    const PointCloud source =
        test::transformed(bumpy_patch(5000, -14, 18, -17, 15, seed), kTrue.inverse());
    const RegistrationResult a = icp(source, prepared, Eigen::Isometry3d::Identity());
    const RegistrationResult b = icp(source, target, Eigen::Isometry3d::Identity());
    EXPECT_EQ(a.target_from_source.matrix(), b.target_from_source.matrix());
  }
}

// Subsampling the source keeps the answer (within the noise of fewer points) and is reported.
TEST(Icp, SourceSubsampling) {
  const PointCloud target = target_patch();
  const PointCloud source = exact_source(target);
  IcpParams p;
  p.max_source_points = 1000;
  const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  EXPECT_EQ(r.correspondences, 1000u);
  const auto e = pose_error(kTrue, r.target_from_source);
  EXPECT_LT(e.translation_mm, 1e-3);  // still a zero-residual problem
  EXPECT_EQ(r.status, RegistrationStatus::Ok) << r.reason;
}

// The neighbour-graph walk (approximate nearest points) lands where the kd-tree lands.
TEST(Icp, GraphCorrespondencesAgreeWithKdTree) {
  const PointCloud target = target_patch();
  PointCloud source = bumpy_patch(8000, -14, 18, -17, 15, 2);
  test::add_noise(source, 0.02, 3);
  source = test::transformed(source, kTrue.inverse());
  const IcpTarget with_graph(target, 16, true);
  for (auto method : {IcpMethod::PointToPlane, IcpMethod::Gicp}) {
    IcpParams p;
    p.method = method;
    const RegistrationResult exact = icp(source, with_graph, Eigen::Isometry3d::Identity(), p);
    p.graph_correspondences = true;
    const RegistrationResult walked = icp(source, with_graph, Eigen::Isometry3d::Identity(), p);
    // Both are within the 4 um of the noisy test above; a walk that stops one sample short
    // changes only which tangent plane a pair uses, well below 1 um on this smooth surface.
    const auto d = pose_error(exact.target_from_source, walked.target_from_source);
    EXPECT_LT(d.translation_mm, 1e-3) << to_string(method);
    EXPECT_LT(d.rotation_rad, 5e-5);
    EXPECT_LT(pose_error(kTrue, walked.target_from_source).translation_mm, 0.004);
    EXPECT_EQ(walked.status, RegistrationStatus::Ok) << walked.reason;
    EXPECT_NEAR(walked.fitness, exact.fitness, 0.01);
  }
}

// A start too far for the first distance of the schedule ends as a status, not a silent Ok; an
// iteration cap too small ends as NotConverged.
TEST(Icp, IterationCapGivesNotConverged) {
  const PointCloud target = target_patch();
  const PointCloud source = exact_source(target);
  IcpParams p;
  p.method = IcpMethod::PointToPoint;
  p.max_iterations = 3;
  const RegistrationResult r = icp(source, target, Eigen::Isometry3d::Identity(), p);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NE(r.status, RegistrationStatus::Ok);
  EXPECT_FALSE(r.reason.empty());
}

}  // namespace
}  // namespace inspect3d::reg
