// solve_calibration on exact synthetic observations (board corners projected through a known
// rig): the solver must return that rig. Plus the bad-input errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <random>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/rig.hpp"
#include "inspect3d/sim/calibration_board.hpp"
#include "inspect3d/sl/calibration.hpp"

namespace inspect3d::sl {
namespace {

// The default rig with distortion and an off-centre principal point, so nothing is trivially
// at its initial guess.
Rig truth_rig() {
  Rig rig = default_rig();
  auto& cam = rig.cameras[0].device.model;
  cam.K(0, 2) += 11.0, cam.K(1, 2) -= 7.0, cam.K(1, 1) *= 1.002;
  cam.distortion = {-0.12, 0.3, 0.0005, -0.0003, 0.0};
  auto& proj = rig.projector.device.model;
  proj.K(0, 2) += 5.0, proj.K(1, 2) += 40.0;  // projectors often have an offset principal point
  proj.distortion = {-0.05, 0.0, 0.0, 0.0, 0.0};
  // Camera 0 is the world of a calibrated rig.
  const Eigen::Isometry3d cam_from_world = rig.cameras[0].device.dev_from_world;
  rig.projector.device.dev_from_world =
      rig.projector.device.dev_from_world * cam_from_world.inverse();
  rig.cameras[0].device.dev_from_world = Eigen::Isometry3d::Identity();
  return rig;
}

// Observations of `count` board poses, with Gaussian pixel noise `sigma_px` (0 = exact).
std::vector<PoseObservations> observe(const Rig& rig, const Eigen::Isometry3d& cam_from_world,
                                      int count, double sigma_px, std::uint64_t seed) {
  sim::BoardSceneParams b;
  sim::BoardPoseParams pp;
  pp.count = count;
  BoardSpec board;
  board.square_mm = b.square_mm;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  auto jitter = [&](Eigen::Vector2d v) {
    if (sigma_px > 0) v += Eigen::Vector2d(noise(rng), noise(rng));
    return v;
  };
  std::vector<PoseObservations> poses;
  for (const auto& world_from_board : sim::board_poses(b, pp)) {
    PoseObservations o;
    o.name = "pose" + std::to_string(poses.size());
    o.cameras.resize(rig.cameras.size());
    o.projector.resize(rig.cameras.size());
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      o.cameras[c].found = true;
      for (const auto& p : board.object_points()) {
        // The rig's world is camera 0; the board poses are given in the default rig's world.
        const Eigen::Vector3d in_cam0 = cam_from_world * world_from_board * p;
        o.cameras[c].corners.push_back(jitter(*rig.cameras[c].device.project_world(in_cam0)));
        o.projector[c].push_back(jitter(*rig.projector.device.project_world(in_cam0)));
      }
    }
    poses.push_back(o);
  }
  return poses;
}

SolveParams sim_params() {
  SolveParams p;
  p.board.square_mm = sim::BoardSceneParams{}.square_mm;
  p.projector_flags.fix_k2 = p.projector_flags.fix_k3 = true;  // the truth has only k1
  p.projector_flags.zero_tangent_dist = true;
  p.camera_flags.fix_k3 = true;
  return p;
}

TEST(CalibrationSolve, RecoversTheRigFromExactCorners) {
  const Rig truth = truth_rig();
  const Eigen::Isometry3d cam_from_world = default_rig().cameras[0].device.dev_from_world;
  const auto poses = observe(truth, cam_from_world, 8, 0.0, 1);
  const CalibrationResult r = solve_calibration(poses, default_rig(), sim_params());
  // Exact corners (float storage, ~1e-4 px) leave only the solver's tolerance: RMS ~1e-4 px and
  // parameters to ~1e-5 relative; the bounds below are 10-100x that.
  EXPECT_LT(r.cameras[0].rms_px, 1e-3);
  EXPECT_LT(r.projector->rms_px, 1e-3);
  EXPECT_LT(r.projector_stereo->rms_px, 1e-3);
  const auto& K = r.rig.cameras[0].device.model.K;
  EXPECT_LT((K - truth.cameras[0].device.model.K).norm(), 0.05);
  EXPECT_NEAR(r.rig.cameras[0].device.model.distortion[0], -0.12, 1e-3);
  EXPECT_LT((r.rig.projector.device.model.K - truth.projector.device.model.K).norm(), 0.05);
  EXPECT_NEAR(r.rig.projector.device.model.distortion[0], -0.05, 1e-3);
  const Eigen::Isometry3d& got = r.rig.projector.device.dev_from_world;
  const Eigen::Isometry3d& want = truth.projector.device.dev_from_world;
  EXPECT_LT((got.translation() - want.translation()).norm(), 1e-3);  // mm
  EXPECT_LT((got.linear() - want.linear()).norm(), 1e-5);
  EXPECT_EQ(r.used_poses.size(), 8u);
  const auto j = calibration_summary_json(r);
  EXPECT_NEAR(j["projector_from_camera"]["t_mm"][0].get<double>(), want.translation().x(), 1e-3);
}

TEST(CalibrationSolve, NoisyCornersGiveTheNoiseLevelAsRms) {
  // 0.2 px noise per axis on every corner. OpenCV's RMS is that of the residual vector length,
  // so its expectation is 0.2 * sqrt(2) * sqrt(1 - P / 2N) with N = 504 points and P = 56
  // (camera: 4 + 4 distortion + 6 per view) or 53 (projector, k1 only): ~0.275 px. Its sampling
  // spread over 1008 residuals is ~2 % (0.006 px); 0.02 is 3x that. The focal length must land
  // within a few tenths of a percent (8 views of 63 corners at up to 30 deg tilt).
  const Rig truth = truth_rig();
  const Eigen::Isometry3d cam_from_world = default_rig().cameras[0].device.dev_from_world;
  const auto poses = observe(truth, cam_from_world, 8, 0.2, 7);
  const CalibrationResult r = solve_calibration(poses, default_rig(), sim_params());
  const double expected = 0.2 * std::sqrt(2.0) * std::sqrt(1.0 - 55.0 / 1008.0);
  EXPECT_NEAR(r.cameras[0].rms_px, expected, 0.02);
  EXPECT_NEAR(r.projector->rms_px, expected, 0.02);
  const double f = truth.cameras[0].device.model.K(0, 0);
  EXPECT_NEAR(r.rig.cameras[0].device.model.K(0, 0), f, 0.005 * f);
  EXPECT_LT((r.rig.projector.device.dev_from_world.translation() -
             truth.projector.device.dev_from_world.translation())
                .norm(),
            1.0);
}

TEST(CalibrationSolve, SecondCameraWithReversedCornerOrder) {
  // A second camera 40 mm to the side, turned 8 deg; in some poses its detector lists the
  // (180-deg symmetric) 9x7 board from the other end. The solver must undo that through the
  // projector coordinates, else cam1_from_cam0 comes out rotated by ~180 deg or not at all.
  Rig truth = truth_rig();
  RigCamera cam1 = truth.cameras[0];
  cam1.name = "cam1";
  cam1.device.dev_from_world = Eigen::Isometry3d::Identity();
  cam1.device.dev_from_world.linear() =
      Eigen::AngleAxisd(8.0 * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  cam1.device.dev_from_world.translation() = Eigen::Vector3d(-40.0, 0.0, 5.0);
  truth.cameras.push_back(cam1);
  const Eigen::Isometry3d cam_from_world = default_rig().cameras[0].device.dev_from_world;
  auto poses = observe(truth, cam_from_world, 8, 0.0, 1);
  for (int p : {2, 5}) {
    std::reverse(poses[p].cameras[1].corners.begin(), poses[p].cameras[1].corners.end());
    std::reverse(poses[p].projector[1].begin(), poses[p].projector[1].end());
  }
  Rig nominal = default_rig();
  nominal.cameras.push_back(nominal.cameras[0]);
  nominal.cameras[1].name = "cam1";
  const CalibrationResult r = solve_calibration(poses, nominal, sim_params());
  ASSERT_EQ(r.camera_stereo.size(), 1u);
  const Eigen::Isometry3d& got = r.rig.cameras[1].device.dev_from_world;
  // Exact observations: the same solver tolerance as above (1e-3 mm, 1e-5 in R).
  EXPECT_LT((got.translation() - cam1.device.dev_from_world.translation()).norm(), 1e-3);
  EXPECT_LT((got.linear() - cam1.device.dev_from_world.linear()).norm(), 1e-5);
  EXPECT_LT(r.camera_stereo[0].rms_px, 1e-3);
}

TEST(CalibrationSolve, NoBoardAnywhereNamesThePoses) {
  std::vector<PoseObservations> poses(3);
  for (size_t i = 0; i < poses.size(); ++i) {
    poses[i].name = "dir" + std::to_string(i);
    poses[i].cameras.resize(1);
  }
  try {
    (void)solve_calibration(poses, default_rig(), SolveParams{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no 9x7 board"), std::string::npos) << msg;
    EXPECT_NE(msg.find("dir0, dir1, dir2"), std::string::npos) << msg;
  }
}

TEST(CalibrationSolve, FewerThanThreePosesIsAnError) {
  const Rig truth = truth_rig();
  const Eigen::Isometry3d cam_from_world = default_rig().cameras[0].device.dev_from_world;
  auto poses = observe(truth, cam_from_world, 4, 0.0, 1);
  poses[1].cameras[0].found = false;
  poses[2].projector[0].assign(63, std::nullopt);
  try {
    (void)solve_calibration(poses, default_rig(), sim_params());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("2 usable board poses"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pose1: board not found"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pose2: fewer than 4 corners"), std::string::npos) << msg;
  }
  // Cameras only: pose 2 is usable again (3 poses).
  SolveParams cams_only = sim_params();
  cams_only.calibrate_projector = false;
  EXPECT_EQ(solve_calibration(poses, default_rig(), cams_only).used_poses.size(), 3u);
}

}  // namespace
}  // namespace inspect3d::sl
