// Calibration from capture directories: load, decode, corner image, observations, solve.
#include "inspect3d/sl/calibration_capture.hpp"

#include <algorithm>
#include <cmath>
#include <complex>

#include "calibration_checks.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::sl {

namespace fs = std::filesystem;

CaptureCalibrationParams procam_recipe() {
  CaptureCalibrationParams p;
  p.corner_image = CornerImageSource::White;
  p.corners.subpix_half_window_px = 0;  // calibrate.py uses the findChessboardCorners output
  p.projector.half_window_px = 8;
  p.projector.min_pixels = 64;
  p.projector.method = HomographyMethod::LeastSquares;
  p.decode.min_modulation_dn = 40.5;  // white - black > 40 on integer DN
  p.decode.gray_min_diff_dn = 5.0;
  return p;
}

CaptureCalibrationParams slstudio_recipe() {
  CaptureCalibrationParams p;
  p.corner_image = CornerImageSource::Modulation;
  p.corners.normalize_image = false;  // SLStudio passes CALIB_CB_ADAPTIVE_THRESH only
  p.corners.subpix_half_window_px = 5;
  p.corners.subpix_zero_zone_px = 1;
  p.projector.half_window_px = 10;
  p.projector.min_pixels = 50;
  p.projector.method = HomographyMethod::Lmeds;
  p.decode.min_modulation_dn = 10.0 / 3.0;  // SLStudio's mask: 3 B > 10
  IntrinsicsFlags& c = p.solve.camera_flags;
  c.fix_aspect_ratio = c.fix_principal_point = c.fix_k2 = c.fix_k3 = c.zero_tangent_dist = true;
  IntrinsicsFlags& q = p.solve.projector_flags;
  q.fix_aspect_ratio = q.fix_k2 = q.fix_k3 = q.zero_tangent_dist = true;
  return p;
}

namespace detail {

void check_same_devices(const Rig& a, const Rig& b, const std::string& where) {
  bool same = a.cameras.size() == b.cameras.size() &&
              a.projector.device.model.width == b.projector.device.model.width &&
              a.projector.device.model.height == b.projector.device.model.height;
  for (size_t c = 0; same && c < a.cameras.size(); ++c)
    same = a.cameras[c].name == b.cameras[c].name &&
           a.cameras[c].device.model.width == b.cameras[c].device.model.width &&
           a.cameras[c].device.model.height == b.cameras[c].device.model.height;
  if (!same)
    throw InputError(where +
                     ": rig: cameras or projector differ (names or sizes) from the "
                     "first capture's");
}

}  // namespace detail

namespace {

using detail::check_same_devices;

int find_constant(const std::vector<FrameSpec>& frames, double level) {
  for (size_t i = 0; i < frames.size(); ++i)
    if (frames[i].kind == FrameSpec::Kind::Constant && frames[i].level == level &&
        !frames[i].inverted)
      return static_cast<int>(i);
  return -1;
}

// (6 / N) |sum_k I_k exp(i delta_k)| over the first run of N sinusoids of one axis and period.
ImageF modulation_image(const Capture& cap, size_t cam, const std::vector<FrameSpec>& frames) {
  const int n = cap.manifest.sequence.steps;
  for (size_t i = 0; i + n <= frames.size(); ++i) {
    if (frames[i].kind != FrameSpec::Kind::Sinusoid) continue;
    const auto& f0 = cap.frames[cam][i];
    ImageF out(f0.width, f0.height);
    std::vector<std::complex<double>> acc(f0.pixels.size());
    for (int k = 0; k < n; ++k) {
      const std::complex<double> w = std::polar(1.0, frames[i + k].phase_rad);
      const auto& f = cap.frames[cam][i + k];
      for (size_t p = 0; p < acc.size(); ++p) acc[p] += static_cast<double>(f.pixels[p]) * w;
    }
    for (size_t p = 0; p < acc.size(); ++p)
      out.pixels[p] = static_cast<float>(6.0 / n * std::abs(acc[p]));
    return out;
  }
  const int white = find_constant(frames, 1.0), black = find_constant(frames, 0.0);
  if (white < 0 || black < 0)
    throw InputError(cap.dir.string() +
                     ": corner image 'modulation' needs sinusoid frames or "
                     "white and black references");
  ImageF out = cap.frames[cam][white];
  for (size_t p = 0; p < out.pixels.size(); ++p)
    out.pixels[p] = std::max(0.0f, out.pixels[p] - cap.frames[cam][black].pixels[p]);
  return out;
}

ImageU8 corner_image(const Capture& cap, size_t cam, CornerImageSource source) {
  const std::vector<FrameSpec> frames = make_frames(cap.manifest.sequence);  // canonical order
  const double scale = 255.0 / ((1 << cap.manifest.cameras[cam].bit_depth) - 1);
  if (source == CornerImageSource::Modulation)
    return to_u8_saturated(modulation_image(cap, cam, frames), scale);
  const int white = find_constant(frames, 1.0);
  if (white < 0)
    throw InputError(cap.dir.string() +
                     ": corner image 'white' needs a white reference frame "
                     "(sequence.references), try the modulation image");
  return to_u8_saturated(cap.frames[cam][white], scale);
}

// Copies the axes `from` codes into `into` (valid = both valid).
void merge_map(ProjectorMap& into, const ProjectorMap& from) {
  if (from.has_up) into.up = from.up, into.sigma_up = from.sigma_up, into.has_up = true;
  if (from.has_vp) into.vp = from.vp, into.sigma_vp = from.sigma_vp, into.has_vp = true;
  for (size_t i = 0; i < into.valid.pixels.size(); ++i)
    into.valid.pixels[i] = into.valid.pixels[i] && from.valid.pixels[i];
}

std::vector<fs::path> capture_dirs(const fs::path& dir) {
  if (fs::exists(dir / "manifest.json")) return {dir};
  std::vector<fs::path> subs;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_directory() && fs::exists(e.path() / "manifest.json")) subs.push_back(e.path());
  std::sort(subs.begin(), subs.end());
  if (subs.empty())
    throw InputError(dir.string() +
                     ": not a capture directory (no manifest.json in it or in "
                     "its sub-directories)");
  return subs;
}

}  // namespace

PoseCapture load_pose(const fs::path& dir, const CaptureCalibrationParams& params) {
  PoseCapture pose;
  pose.name = dir.string();
  const std::vector<fs::path> subs = capture_dirs(dir);
  for (size_t s = 0; s < subs.size(); ++s) {
    const Capture cap = load_capture(subs[s]);
    const std::string where = (subs[s] / "manifest.json").string();
    if (s == 0) pose.rig = cap.manifest.rig;
    check_same_devices(pose.rig, cap.manifest.rig, where);
    for (size_t c = 0; c < cap.frames.size(); ++c) {
      DecodeParams dp = params.decode;
      dp.bit_depth = cap.manifest.cameras[c].bit_depth;
      ProjectorMap map = decode(cap.frames[c], cap.manifest.sequence, dp);
      if (s == 0) {
        pose.corner_images.push_back(corner_image(cap, c, params.corner_image));
        pose.maps.push_back(std::move(map));
      } else {
        merge_map(pose.maps[c], map);
      }
    }
  }
  return pose;
}

PoseObservations observe_pose(const PoseCapture& pose, const CaptureCalibrationParams& params) {
  PoseObservations o;
  o.name = pose.name;
  for (size_t c = 0; c < pose.corner_images.size(); ++c) {
    o.cameras.push_back(detect_board(pose.corner_images[c], params.solve.board, params.corners));
    if (o.cameras.back().found && params.solve.calibrate_projector)
      o.projector.push_back(
          projector_corners(pose.maps[c], o.cameras.back().corners, params.projector));
    else
      o.projector.emplace_back(o.cameras.back().corners.size());
  }
  return o;
}

namespace detail {

std::vector<PoseObservations> observe_poses(const std::vector<fs::path>& dirs,
                                            const CaptureCalibrationParams& params, Rig& nominal,
                                            const std::function<void(int, int)>& progress) {
  if (dirs.empty()) throw InputError("calibration: no pose directories given");
  // Before decoding anything: a bad ChArUco description is found in milliseconds.
  if (params.solve.board.type == BoardType::Charuco)
    validate_board(params.solve.board, "calibration");
  std::vector<PoseObservations> poses;
  for (size_t i = 0; i < dirs.size(); ++i) {
    const PoseCapture pose = load_pose(dirs[i], params);
    if (i == 0) nominal = pose.rig;
    check_same_devices(nominal, pose.rig, dirs[i].string());
    poses.push_back(observe_pose(pose, params));
    if (progress) progress(static_cast<int>(i + 1), static_cast<int>(dirs.size()));
  }
  return poses;
}

}  // namespace detail

CalibrationResult calibrate_captures(const std::vector<fs::path>& dirs,
                                     const CaptureCalibrationParams& params) {
  Rig nominal;
  const std::vector<PoseObservations> poses = detail::observe_poses(dirs, params, nominal);
  return solve_calibration(poses, nominal, params.solve);
}

}  // namespace inspect3d::sl
