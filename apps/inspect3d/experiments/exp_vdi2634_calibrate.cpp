// vdi2634: the rig under test and its calibration from simulated board captures
// (exp_vdi2634.hpp). The board captures are rendered in memory and go through the library's
// calibration steps one by one (sl::observe_pose, sl::solve_calibration), as calibrate_captures
// does with capture directories.
#include <array>
#include <cmath>
#include <numbers>

#include "exp_vdi2634.hpp"
#include "inspect3d/core/camera.hpp"
#include "inspect3d/sim/calibration_board.hpp"
#include "inspect3d/sl/calibration_capture.hpp"
#include "inspect3d/sl/calibration_charuco.hpp"

namespace inspect3d::cli::vdi {

namespace {

using nlohmann::json;

// Both projector axes coded (the projector corners need up and vp): multi-frequency 4-step
// 16/128/640 px, as tests/calibration_fixture.hpp.
SequenceSpec board_sequence(const Rig& rig) {
  SequenceSpec s;
  s.family = "multi_frequency";
  s.projector_width = rig.projector.device.model.width;
  s.projector_height = rig.projector.device.model.height;
  s.axes = {Axis::X, Axis::Y};
  s.steps = 4;
  s.periods_px = {16.0, 128.0, 640.0};
  return s;
}

sl::BoardSpec board_spec(sl::BoardType type) {
  sl::BoardSpec b{9, 7, sim::BoardSceneParams{}.square_mm};
  b.type = type;
  return b;
}

sim::BoardSceneParams board_scene(const sl::BoardSpec& spec) {
  sim::BoardSceneParams board;
  if (spec.type == sl::BoardType::Charuco) {
    board.texels_per_square = 56;  // 6 texels per marker cell (BoardSceneParams::pattern)
    board.pattern = sl::charuco_board_image(spec, board.texels_per_square);
  }
  return board;
}

// The checkerboard poses; ChArUco adds 3 partly outside the view (what ChArUco is for), as
// tests/sl/calibration_charuco_sim_test.cpp.
std::vector<Eigen::Isometry3d> poses_for(const sim::BoardSceneParams& board, sl::BoardType type,
                                         int count) {
  sim::BoardPoseParams pp;
  pp.count = count;
  std::vector<Eigen::Isometry3d> poses = sim::board_poses(board, pp);
  if (type != sl::BoardType::Charuco) return poses;
  const std::array<std::pair<int, Eigen::Vector3d>, 3> partial{
      {{1, {20.0, 0.0, 0.0}}, {4, {-20.0, 0.0, 0.0}}, {6, {0.0, 16.0, 0.0}}}};
  for (const auto& [k, shift] : partial) {
    if (k >= count) continue;
    poses.push_back(poses[k]);
    poses.back().translation() += shift;
  }
  return poses;
}

// One board pose rendered by every camera: the decoded map and the white frame (corner image).
sl::PoseCapture capture_pose(const sim::Scene& scene, const Rig& truth, const SequenceSpec& seq,
                             const sim::RenderSettings& render, const std::string& name) {
  std::vector<FrameSpec> frames = make_frames(seq);
  frames.push_back(FrameSpec{});  // Constant 1.0: white, the image the corners are found in
  const sim::RenderResult rr = sim::render_capture(scene, truth, frames, render);
  sl::PoseCapture pose;
  pose.name = name;
  pose.rig = truth;
  for (const sim::CameraRender& cam : rr.cameras) {
    std::vector<ImageF> f = to_float_frames(cam.frames);
    const double dn_max = (1 << cam.bits) - 1;
    pose.corner_images.push_back(sl::to_u8_saturated(f.back(), 255.0 / dn_max));
    f.pop_back();
    sl::DecodeParams dp;
    dp.bit_depth = cam.bits;
    pose.maps.push_back(sl::decode(f, seq, dp));
  }
  return pose;
}

double angle_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear() * b.linear().transpose()).angle() * 180.0 / std::numbers::pi;
}

json device_errors(const PinholeModel& got, const PinholeModel& want, double rms_px) {
  return {{"fx_error_px", exp::round_to(got.K(0, 0) - want.K(0, 0), 3)},
          {"fy_error_px", exp::round_to(got.K(1, 1) - want.K(1, 1), 3)},
          {"cx_error_px", exp::round_to(got.K(0, 2) - want.K(0, 2), 3)},
          {"cy_error_px", exp::round_to(got.K(1, 2) - want.K(1, 2), 3)},
          {"k1", exp::round_to(got.distortion[0], 5)},
          {"rms_px", exp::round_to(rms_px, 4)}};
}

json pose_errors(const Eigen::Isometry3d& got, const Eigen::Isometry3d& want) {
  return {{"translation_error_um",
           exp::round_to((got.translation() - want.translation()).norm() * 1e3, 1)},
          {"baseline_error_um",
           exp::round_to((got.translation().norm() - want.translation().norm()) * 1e3, 1)},
          {"rotation_error_deg", exp::round_to(angle_deg(got, want), 5)}};
}

json summary(const sl::CalibrationResult& r, const Rig& truth) {
  const Eigen::Isometry3d cam0 = truth.cameras[0].device.dev_from_world;
  json j = {{"used_poses", r.used_poses.size()},
            {"skipped_poses", r.skipped_poses},
            {"cam0", device_errors(r.rig.cameras[0].device.model, truth.cameras[0].device.model,
                                   r.cameras[0].rms_px)},
            {"cam1", device_errors(r.rig.cameras[1].device.model, truth.cameras[1].device.model,
                                   r.cameras[1].rms_px)},
            {"projector", device_errors(r.rig.projector.device.model, truth.projector.device.model,
                                        r.projector->rms_px)}};
  j["projector_from_cam0"] = pose_errors(r.rig.projector.device.dev_from_world,
                                         truth.projector.device.dev_from_world * cam0.inverse());
  j["cam1_from_cam0"] = pose_errors(r.rig.cameras[1].device.dev_from_world,
                                    truth.cameras[1].device.dev_from_world * cam0.inverse());
  j["projector_stereo_rms_px"] = exp::round_to(r.projector_stereo->rms_px, 4);
  if (!r.camera_stereo.empty())
    j["camera_stereo_rms_px"] = exp::round_to(r.camera_stereo[0].rms_px, 4);
  return j;
}

}  // namespace

Rig true_rig(int bin) {
  Rig rig = default_rig();
  RigCamera second = rig.cameras[0];
  second.name = "cam1";
  const double a = 40.5 * std::numbers::pi / 180.0;
  second.device.dev_from_world = look_at(150.0 * Eigen::Vector3d(std::sin(a), 0, std::cos(a)),
                                         Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 0));
  rig.cameras.push_back(second);
  if (bin <= 1) return rig;
  for (size_t c = 0; c < rig.cameras.size(); ++c) {  // exp::bin_camera bins camera 0
    std::swap(rig.cameras[0], rig.cameras[c]);
    rig = exp::bin_camera(rig, bin);
    std::swap(rig.cameras[0], rig.cameras[c]);
  }
  return rig;
}

Calibration calibrate(const Rig& truth, sl::BoardType type, int poses,
                      const sim::RenderSettings& render, const ExperimentOptions& o) {
  sl::CaptureCalibrationParams params;
  params.solve.board = board_spec(type);
  // The truth has no distortion; k1 is estimated (a user would), the higher terms would only
  // add noise over a ~20 deg field (as tests/sl/calibration_sim_test.cpp).
  for (sl::IntrinsicsFlags* f : {&params.solve.camera_flags, &params.solve.projector_flags})
    f->zero_tangent_dist = f->fix_k2 = f->fix_k3 = true;
  const sim::BoardSceneParams board = board_scene(params.solve.board);
  const SequenceSpec seq = board_sequence(truth);
  std::vector<sl::PoseObservations> observations;
  const std::vector<Eigen::Isometry3d> list = poses_for(board, type, poses);
  for (size_t k = 0; k < list.size(); ++k) {
    sim::RenderSettings rs = render;
    rs.seed = render.seed * 1000 + k;  // independent noise per pose
    const std::string name = "pose" + std::to_string(k);
    const sl::PoseCapture pose =
        capture_pose(sim::make_board_scene(board, list[k]), truth, seq, rs, name);
    observations.push_back(sl::observe_pose(pose, params));
    count_step(o, "board poses");
    exp::log_line(o, name + ": " + std::to_string(observations.back().cameras[0].corners.size()) +
                         " corners in cam0, " +
                         std::to_string(observations.back().cameras[1].corners.size()) +
                         " in cam1");
  }
  Calibration c;
  c.board = type == sl::BoardType::Charuco ? "charuco" : "checkerboard";
  c.result = sl::solve_calibration(observations, truth, params.solve);
  c.summary = summary(c.result, truth);
  return c;
}

}  // namespace inspect3d::cli::vdi
