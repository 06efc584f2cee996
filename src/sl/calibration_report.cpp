// Uncertainties of a rig calibration and the rig file of estimated values
// (sl/calibration_report.hpp).
#include "inspect3d/sl/calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "calibration_checks.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/json_util.hpp"

namespace inspect3d::sl {

namespace fs = std::filesystem;

namespace {

using detail::board_ok;

ViewPoints corners(const BoardDetection& d) {
  ViewPoints v;
  for (size_t i = 0; i < d.corners.size(); ++i)
    v.object_index.push_back(d.id(i)), v.image_points.push_back(d.corners[i]);
  return v;
}

ViewPoints projector_corners(const BoardDetection& d,
                             const std::vector<std::optional<Eigen::Vector2d>>& proj) {
  ViewPoints v;
  for (size_t i = 0; i < proj.size(); ++i)
    if (proj[i]) v.object_index.push_back(d.id(i)), v.image_points.push_back(*proj[i]);
  return v;
}

double view_rms(const ViewPoints& v, const std::vector<Eigen::Vector3d>& obj, const PinholeModel& m,
                const Eigen::Isometry3d& dev_from_board) {
  double sse = 0.0;
  for (size_t i = 0; i < v.object_index.size(); ++i) {
    const auto uv = m.project(dev_from_board * obj[v.object_index[i]]);
    sse += uv ? (*uv - v.image_points[i]).squaredNorm() : 1e12;
  }
  return std::sqrt(sse / static_cast<double>(v.object_index.size()));
}

// One device's views, per pose (empty where unused), matched to the calibration's board poses:
// solve_calibration may have reversed a checkerboard's corner list (a board that looks the same
// turned by 180 deg), so the order whose RMS at the solution is the recorded view RMS is kept.
struct DeviceViews {
  std::vector<ViewPoints> per_pose;
  std::vector<ViewPoints> used;  ///< the non-empty ones, in DeviceCalibration's order
  std::vector<std::string> names;
};

DeviceViews match_views(std::vector<ViewPoints> raw, const DeviceCalibration& d,
                        const std::vector<PoseObservations>& poses, const BoardSpec& board,
                        const std::string& device) {
  const std::vector<Eigen::Vector3d> obj = board.object_points();
  DeviceViews out;
  size_t k = 0;
  for (size_t p = 0; p < raw.size(); ++p) {
    ViewPoints& v = raw[p];
    if (v.object_index.size() < 4) v = {};
    if (v.object_index.empty()) continue;
    if (k >= d.dev_from_board.size()) break;
    ViewPoints rev = v;
    std::reverse(rev.image_points.begin(), rev.image_points.end());
    const double rms = view_rms(v, obj, d.model, d.dev_from_board[k]);
    const double rms_rev = view_rms(rev, obj, d.model, d.dev_from_board[k]);
    if (board.type == BoardType::Checkerboard && rms_rev < rms) v = rev;
    const double best = std::min(rms, board.type == BoardType::Checkerboard ? rms_rev : rms);
    if (std::abs(best - d.view_rms_px[k]) > 1e-6 * std::max(1.0, d.view_rms_px[k]))
      throw Error("calibration uncertainty: " + device + " view " + poses[p].name +
                  " does not match the solution (RMS " + format_number(best) + " vs " +
                  format_number(d.view_rms_px[k]) + " px)");
    out.used.push_back(v), out.names.push_back(poses[p].name), ++k;
  }
  if (k != d.dev_from_board.size())
    throw Error("calibration uncertainty: " + device + ": " + std::to_string(k) + " views for " +
                std::to_string(d.dev_from_board.size()) + " calibrated board poses");
  out.per_pose = std::move(raw);
  return out;
}

}  // namespace

RigUncertainty rig_uncertainty(const std::vector<PoseObservations>& poses,
                               const CalibrationResult& r, const SolveParams& params) {
  RigUncertainty u;
  const BoardSpec& board = params.board;
  std::vector<DeviceViews> cams;
  for (size_t c = 0; c < r.cameras.size(); ++c) {
    std::vector<ViewPoints> raw(poses.size());
    for (size_t p = 0; p < poses.size(); ++p)
      if (board_ok(poses[p], c, board)) raw[p] = corners(poses[p].cameras[c]);
    cams.push_back(match_views(raw, r.cameras[c], poses, board, "camera " + r.rig.cameras[c].name));
    u.cameras.push_back(intrinsics_uncertainty(cams[c].used, board, r.cameras[c].model,
                                               r.cameras[c].dev_from_board, params.camera_flags));
    u.cameras.back().view_names = cams[c].names;
  }
  for (size_t c = 1; c < r.cameras.size() && c - 1 < r.camera_stereo.size(); ++c)
    u.camera_stereo.push_back(extrinsics_uncertainty(
        {cams[0].per_pose, cams[c].per_pose, r.cameras[0], r.cameras[c], params.camera_flags,
         params.camera_flags, r.camera_stereo[c - 1].b_from_a},
        board));
  if (!r.projector || !r.projector_stereo) return u;
  std::vector<ViewPoints> raw(poses.size());
  for (size_t p = 0; p < poses.size(); ++p)
    if (board_ok(poses[p], 0, board) && !poses[p].projector.empty())
      raw[p] = projector_corners(poses[p].cameras[0], poses[p].projector[0]);
  const DeviceViews pv = match_views(raw, *r.projector, poses, board, "projector");
  u.projector = intrinsics_uncertainty(pv.used, board, r.projector->model,
                                       r.projector->dev_from_board, params.projector_flags);
  u.projector->view_names = pv.names;
  u.projector_stereo = extrinsics_uncertainty(
      {cams[0].per_pose, pv.per_pose, r.cameras[0], *r.projector, params.camera_flags,
       params.projector_flags, r.projector_stereo->b_from_a},
      board);
  return u;
}

}  // namespace inspect3d::sl
