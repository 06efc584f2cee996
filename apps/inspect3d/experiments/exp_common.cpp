// Rigs and the in-memory scanner of the accuracy experiments (exp_common.hpp).
#include "exp_common.hpp"

#include <cmath>
#include <limits>
#include <ostream>

#include "../sequence_arg.hpp"
#include "inspect3d/core/error.hpp"

namespace inspect3d::cli::exp {

// ---- Rigs ------------------------------------------------------------------------------------

Rig paper_rig() { return default_rig(); }

namespace {
void scale_distances(PosedDevice& dev, double factor) {
  // x_dev = R x + t with t = -R c: moving the centre c to factor * c scales t by factor.
  dev.dev_from_world.translation() *= factor;
}
}  // namespace

Rig scaled_rig(double factor) {
  Rig rig = paper_rig();
  for (RigCamera& cam : rig.cameras) {
    scale_distances(cam.device, factor);
    cam.lens.focus_distance_mm *= factor;
  }
  scale_distances(rig.projector.device, factor);
  // The renderer normalizes projector irradiance at the projector's focus distance, so scaling it
  // keeps the radiance (and the sensor signal) at the part the same as in the paper rig.
  rig.projector.lens.focus_distance_mm *= factor;
  return rig;
}

Rig crop_camera(const Rig& rig, int width, int height) {
  Rig out = rig;
  PinholeModel& m = out.cameras.at(0).device.model;
  const int x0 = (m.width - width) / 2, y0 = (m.height - height) / 2;
  m.K(0, 2) -= x0;  // pixel (x0, y0) of the full sensor becomes pixel (0, 0) of the window
  m.K(1, 2) -= y0;
  m.width = width;
  m.height = height;
  return out;
}

Rig bin_camera(const Rig& rig, int factor) {
  Rig out = rig;
  RigCamera& cam = out.cameras.at(0);
  PinholeModel& m = cam.device.model;
  const double f = factor;
  m.width /= factor;
  m.height /= factor;
  m.K(0, 0) /= f;
  m.K(1, 1) /= f;
  m.K(0, 1) /= f;
  // Pixel centres: full-sensor coordinate x maps to (x + 0.5) / f - 0.5 in the binned grid.
  m.K(0, 2) = (m.K(0, 2) + 0.5) / f - 0.5;
  m.K(1, 2) = (m.K(1, 2) + 0.5) / f - 0.5;
  cam.lens.pixel_pitch_mm *= f;
  return out;
}

SequenceSpec family_sequence(const std::string& family, const Rig& rig) {
  const PinholeModel& p = rig.projector.device.model;
  return sequence_from_arg(family, p.width, p.height);
}

// ---- Scanner ---------------------------------------------------------------------------------

struct SceneScanner::Impl {
  const Rig& rig;
  sim::CaptureRenderer renderer;
  sim::RenderResult work;  ///< ground truth once, frames reused per render
  sl::CameraRays rays;

  Impl(const sim::Scene& scene, const Rig& r, const sim::RenderSettings& render)
      : rig(r),
        renderer(scene, r, render),
        work(renderer.start_result()),
        rays(sl::make_camera_rays(r.cameras.at(0).device.model)) {}
};

SceneScanner::SceneScanner(const sim::Scene& scene, const Rig& rig,
                           const sim::RenderSettings& render, Progress* progress)
    : impl_(std::make_unique<Impl>(scene, rig, render)), progress_(progress) {}
SceneScanner::~SceneScanner() = default;

const sim::GroundTruthImages& SceneScanner::ground_truth() const {
  return impl_->work.cameras.at(0).ground_truth;
}
const Rig& SceneScanner::rig() const { return impl_->rig; }

namespace {
ImageU8 saturation_mask(const std::vector<ImageF>& frames, double dn_max) {
  ImageU8 sat(frames.at(0).width, frames.at(0).height, 0);
  for (const ImageF& f : frames)
    for (size_t i = 0; i < f.size(); ++i)
      if (f.pixels[i] >= dn_max) sat.pixels[i] = 1;
  return sat;
}
}  // namespace

std::vector<ImageF> SceneScanner::render(const SequenceSpec& sequence, int stream) {
  const PinholeModel& proj = impl_->rig.projector.device.model;
  if (sequence.projector_width != proj.width || sequence.projector_height != proj.height)
    throw InputError("experiment: sequence " + sequence.family + " is for a " +
                     std::to_string(sequence.projector_width) + "x" +
                     std::to_string(sequence.projector_height) + " projector, the rig has " +
                     std::to_string(proj.width) + "x" + std::to_string(proj.height));
  const std::vector<FrameSpec> frames = make_frames(sequence);
  for (auto& cam : impl_->work.cameras) cam.frames.clear();
  for (size_t k = 0; k < frames.size(); ++k)
    impl_->renderer.render_frame(stream * 1000 + static_cast<int>(k), frames[k], impl_->work);
  std::vector<ImageF> out = to_float_frames(impl_->work.cameras.at(0).frames);
  for (auto& cam : impl_->work.cameras) cam.frames.clear();
  if (progress_) progress_->tick("scans");
  return out;
}

Scan SceneScanner::scan(const SequenceSpec& sequence, const ScanParams& params, int stream) {
  return reconstruct(render(sequence, stream), sequence, params);
}

Scan SceneScanner::reconstruct(const std::vector<ImageF>& frames, const SequenceSpec& sequence,
                               const ScanParams& params) const {
  const RigCamera& cam = impl_->rig.cameras.at(0);
  sl::DecodeParams dp = params.decode;
  dp.bit_depth = cam.sensor.bits;
  if (params.noise_from_rig_sensor && dp.noise_sigma_dn == 0.0) dp.sensor = cam.sensor;
  Scan s;
  s.frames = frames.size();
  s.saturated = saturation_mask(frames, cam.sensor.dn_max());
  s.map = sl::decode(frames, sequence, dp);
  const PinholeModel& m = cam.device.model;
  if (s.map.width != m.width || s.map.height != m.height ||
      !s.map.valid.same_size(m.width, m.height)) {
    s.status = "decoder returned no map: " + s.map.status;
    s.cloud.resize_organized(m.width, m.height);
    return s;
  }
  sl::TriangulationResult tri;
  sl::triangulate(s.map, cam.device, impl_->rig.projector.device, impl_->rays, params.triangulation,
                  tri);
  s.cloud = std::move(tri.cloud);
  s.stats = tri.stats;
  s.status = tri.status;
  return s;
}

std::vector<double> ground_truth_range(const sim::GroundTruthImages& gt,
                                       const PosedDevice& camera) {
  const Eigen::Vector3d c = camera.centre_in_world();
  std::vector<double> range(static_cast<size_t>(gt.width) * gt.height,
                            std::numeric_limits<double>::quiet_NaN());
  for (size_t i = 0; i < range.size(); ++i) {
    const Eigen::Vector3d p(gt.xyz[3 * i], gt.xyz[3 * i + 1], gt.xyz[3 * i + 2]);
    if (p.allFinite()) range[i] = (p - c).norm();
  }
  return range;
}

nlohmann::json noise_settings_json(const Rig& rig, const sim::RenderSettings& render) {
  const RigCamera& cam = rig.cameras.at(0);
  const SensorModel& s = cam.sensor;
  const double white_e = s.exposure_ms * s.responsivity_e_per_ms;  // radiance 1 (docs 2.1)
  return {{"camera_bits", s.bits},
          {"exposure_ms", s.exposure_ms},
          {"responsivity_e_per_ms", s.responsivity_e_per_ms},
          {"full_well_e", s.full_well_e},
          {"gain", s.gain},
          {"read_noise_e", s.read_noise_e},
          {"shot_noise", s.shot_noise && render.noise},
          {"read_noise", render.noise},
          {"white_signal_e", white_e},
          {"white_signal_dn", round_to(s.gain * white_e * s.dn_max() / s.full_well_e, 2)},
          {"projector_bits", rig.projector.bits},
          {"projector_black_level", rig.projector.black_level},
          {"ambient", rig.ambient},
          {"rays_per_pixel", render.rays_per_pixel},
          {"defocus", render.blur},
          {"camera_f_number", cam.lens.f_number},
          {"camera_px", {cam.device.model.width, cam.device.model.height}}};
}

void log_line(const ExperimentOptions& options, const std::string& text) {
  if (options.log) *options.log << text << std::endl;
}

double round_to(double value, int digits) {
  if (!std::isfinite(value)) return value;
  const double s = std::pow(10.0, digits);
  return std::round(value * s) / s;
}

}  // namespace inspect3d::cli::exp
