#pragma once
// A small, exactly known structured-light capture for pipeline tests, rendered analytically
// (independent of the simulator): the default rig with its camera scaled down, a plane, and each
// frame's value sampled at the surface point seen by every camera pixel centre:
//   DN = round(dark_dn + span_dn * value(u))   inside the projector image, dark_dn outside,
// where u is the coded coordinate (up or vp) of that point. Binary frames (Gray bits, strips,
// lines, constants) are taken at the projector pixel containing the point (code words change at
// pixel boundaries, u = k + 0.5, which is what decoders assume); sinusoids at the continuous u
// (an ideal, smooth fringe). Each camera pixel averages a grid of such samples over its square
// footprint. No blur, no noise: 8-bit rounding is the only error.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/capture.hpp"
#include "inspect3d/core/image_io.hpp"
#include "inspect3d/core/json_util.hpp"

namespace inspect3d::test {

struct SyntheticCaptureOptions {
  int camera_width = 320;  ///< the default 1280x960 camera, scaled (same field of view)
  int camera_height = 240;
  std::string family = "gray_phase";
  Eigen::Vector3d plane_normal = Eigen::Vector3d(0.1, -0.05, 1.0).normalized();
  double plane_offset = 2.0;  ///< plane: normal . X = offset (world, mm)
  double dark_dn = 20.0;
  double span_dn = 200.0;
  /// Camera pixels integrate supersample^2 point samples (box footprint): a pixel that straddles
  /// a Gray-code edge sees a mixed, weak bit, as a real camera does.
  int supersample = 4;
};

/// default_rig() with the camera resampled to w x h (pixel-centre convention kept).
inline Rig scaled_rig(int w, int h) {
  Rig rig = default_rig();
  PinholeModel& m = rig.cameras[0].device.model;
  const double sx = static_cast<double>(w) / m.width, sy = static_cast<double>(h) / m.height;
  m.K(0, 0) *= sx;
  m.K(1, 1) *= sy;
  m.K(0, 2) = (m.K(0, 2) + 0.5) * sx - 0.5;
  m.K(1, 2) = (m.K(1, 2) + 0.5) * sy - 0.5;
  m.width = w;
  m.height = h;
  return rig;
}

/// scaled_rig(640, 480) plus a second camera "cam1" 40.5 deg off axis on the projector's side,
/// looking at the origin from 150 mm: a 136 mm camera-camera baseline along x.
inline Rig two_camera_rig_640x480() {
  Rig rig = scaled_rig(640, 480);
  RigCamera second = rig.cameras[0];
  second.name = "cam1";
  const double a = 40.5 * std::numbers::pi / 180.0;
  second.device.dev_from_world = look_at(150.0 * Eigen::Vector3d(std::sin(a), 0, std::cos(a)),
                                         Eigen::Vector3d::Zero(), Eigen::Vector3d(0, -1, 0));
  rig.cameras.push_back(second);
  return rig;
}

/// Adds every frame's value at the surface point seen through camera position `px` to `acc`.
inline void add_sample(const SyntheticCaptureOptions& o, const CaptureManifest& m,
                       const PosedDevice& cam, const PosedDevice& proj, const Eigen::Vector2d& px,
                       std::vector<double>& acc) {
  Eigen::Vector3d origin, dir;
  cam.ray_world(px, origin, dir);
  const double t = (o.plane_offset - o.plane_normal.dot(origin)) / o.plane_normal.dot(dir);
  const auto uv = proj.project_world(origin + t * dir);
  if (!uv || uv->x() <= -0.5 || uv->x() >= proj.model.width - 0.5 || uv->y() <= -0.5 ||
      uv->y() >= proj.model.height - 0.5)
    return;  // not lit
  for (size_t k = 0; k < m.frames.size(); ++k) {
    const FrameSpec& f = m.frames[k];
    const double u = f.axis == Axis::X ? uv->x() : uv->y();
    acc[k] += f.kind == FrameSpec::Kind::Sinusoid ? f.value(u) : f.value(std::round(u));
  }
}

/// In-memory capture (frames in canonical order, as load_capture returns them).
inline Capture render_synthetic_capture(const SyntheticCaptureOptions& o) {
  Capture cap;
  CaptureManifest& m = cap.manifest;
  m.rig = scaled_rig(o.camera_width, o.camera_height);
  const PosedDevice& cam = m.rig.cameras[0].device;
  const PosedDevice& proj = m.rig.projector.device;
  m.sequence.family = o.family;
  m.sequence.projector_width = proj.model.width;
  m.sequence.projector_height = proj.model.height;
  m.frames = make_frames(m.sequence);
  CameraFrames cf;
  cf.camera = m.rig.cameras[0].name;
  for (size_t k = 0; k < m.frames.size(); ++k)
    cf.files.push_back("frame_" + std::to_string(k) + ".png");
  m.cameras.push_back(cf);
  const int w = o.camera_width, h = o.camera_height;
  cap.frames.assign(1, std::vector<ImageF>(m.frames.size(), ImageF(w, h, 0.0f)));
  tbb::parallel_for(0, h, [&](int y) {
    std::vector<double> acc(m.frames.size());
    for (int x = 0; x < w; ++x) {
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int sy = 0; sy < o.supersample; ++sy)
        for (int sx = 0; sx < o.supersample; ++sx) {
          const Eigen::Vector2d px(x - 0.5 + (sx + 0.5) / o.supersample,
                                   y - 0.5 + (sy + 0.5) / o.supersample);
          add_sample(o, m, cam, proj, px, acc);
        }
      for (size_t k = 0; k < m.frames.size(); ++k) {
        const double v = acc[k] / (o.supersample * o.supersample);
        cap.frames[0][k](x, y) = static_cast<float>(std::round(o.dark_dn + o.span_dn * v));
      }
    }
  });
  return cap;
}

/// Writes the capture as a directory (manifest.json + 8-bit PNGs).
inline void write_capture_dir(const std::filesystem::path& dir, const Capture& cap) {
  std::filesystem::create_directories(dir);
  const CameraFrames& cf = cap.manifest.cameras[0];
  for (size_t k = 0; k < cf.files.size(); ++k) {
    const ImageF& f = cap.frames[0][k];
    ImageU8 img(f.width, f.height);
    for (size_t i = 0; i < f.size(); ++i)
      img.pixels[i] = static_cast<std::uint8_t>(std::clamp(f.pixels[i], 0.0f, 255.0f));
    write_png(dir / cf.files[k], img);
  }
  write_text_file(dir / "manifest.json", manifest_to_json(cap.manifest).dump(1) + "\n");
}

/// Distance of a world point to the capture's plane.
inline double plane_distance(const SyntheticCaptureOptions& o, const Eigen::Vector3d& p) {
  return o.plane_normal.dot(p) - o.plane_offset;
}

}  // namespace inspect3d::test
