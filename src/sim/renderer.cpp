#include "inspect3d/sim/renderer.hpp"

#include <tbb/task_arena.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "camera_trace.hpp"
#include "frame_shading.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/sim/raycaster.hpp"
#include "inspect3d/sim/sensor.hpp"

namespace inspect3d::sim {

nlohmann::json render_settings_to_json(const RenderSettings& s) {
  return {{"rays_per_pixel", s.rays_per_pixel},
          {"seed", s.seed},
          {"noise", s.noise},
          {"blur", s.blur},
          {"gamma", s.gamma}};
}

namespace {

void check_lens(const LensModel& l, const std::string& where) {
  if (l.f_number > 0.0 &&
      !(l.focus_distance_mm > l.focal_length_mm && l.focal_length_mm > 0 && l.pixel_pitch_mm > 0))
    throw input_error(where, "lens",
                      "need focus_distance_mm > focal_length_mm > 0 and "
                      "pixel_pitch_mm > 0 for defocus");
}

void validate(const Rig& rig, const RenderSettings& s) {
  const std::string where = "rig";
  if (rig.cameras.empty()) throw input_error(where, "cameras", "the rig has no camera");
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string cam = "cameras[" + std::to_string(i) + "]";
    validate_sensor(rig.cameras[i].sensor, where + ": " + cam);
    check_lens(rig.cameras[i].lens, where + ": " + cam);
  }
  const RigProjector& p = rig.projector;
  if (!p.calibrated)
    throw input_error(where, "projector.calibrated",
                      "false: the projector's K, R and t are placeholders, and a capture cannot be "
                      "rendered without them (simulate with the calibrated rig; reconstruct may "
                      "still ignore the projector)");
  if (p.bits < 0 || p.bits > 16)
    throw input_error(where, "projector.bits", std::to_string(p.bits) + " (need 0..16)");
  if (!(p.brightness >= 0.0) || !std::isfinite(p.brightness))
    throw input_error(where, "projector.brightness", "need a finite value >= 0");
  if (!(p.black_level >= 0.0 && p.black_level < 1.0))
    throw input_error(where, "projector.black_level", "need 0 <= black_level < 1");
  if (!(p.lens.focus_distance_mm > 0.0))
    throw input_error(where, "projector.lens.focus_distance_mm",
                      "need > 0 (it is the brightness reference distance)");
  check_lens(p.lens, where + ": projector");
  if (!(rig.ambient >= 0.0) || !std::isfinite(rig.ambient))
    throw input_error(where, "ambient", "need a finite value >= 0");
  if (s.rays_per_pixel < 1)
    throw input_error("render settings", "rays_per_pixel",
                      std::to_string(s.rays_per_pixel) + " (need >= 1)");
  if (s.threads < 0)
    throw input_error("render settings", "threads", std::to_string(s.threads) + " (need >= 0)");
}

}  // namespace

struct CaptureRenderer::Impl {
  const Scene& scene;
  const Rig& rig;
  RenderSettings settings;
  mutable tbb::task_arena arena;
  std::vector<detail::CameraTrace> traces;
  float max_proj_level = 0.0f;

  Impl(const Scene& sc, const Rig& r, const RenderSettings& s)
      : scene(sc),
        rig(r),
        settings(s),
        arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic) {}
};

CaptureRenderer::CaptureRenderer(const Scene& scene, const Rig& rig, const RenderSettings& settings)
    : impl_(std::make_unique<Impl>(scene, rig, settings)) {
  validate(rig, settings);
  impl_->arena.execute([&] {
    // Only the geometry pass needs the BVH.
    const Raycaster raycaster(scene, RaycasterOptions{settings.embree_isa});
    for (size_t c = 0; c < rig.cameras.size(); ++c) {
      impl_->traces.push_back(
          detail::trace_camera(raycaster, rig, static_cast<int>(c), impl_->settings));
      impl_->max_proj_level = std::max(impl_->max_proj_level, impl_->traces.back().max_proj_level);
    }
  });
}

CaptureRenderer::~CaptureRenderer() = default;

RenderResult CaptureRenderer::start_result() const {
  RenderResult r;
  for (size_t c = 0; c < impl_->rig.cameras.size(); ++c) {
    CameraRender cr;
    cr.camera = impl_->rig.cameras[c].name;
    cr.bits = impl_->rig.cameras[c].sensor.bits;
    cr.ground_truth = impl_->traces[c].ground_truth;
    r.cameras.push_back(std::move(cr));
  }
  r.camera_rays = camera_rays();
  r.shadow_rays = shadow_rays();
  return r;
}

void CaptureRenderer::render_frame(int frame_index, const FrameSpec& frame,
                                   RenderResult& result) const {
  const Impl& im = *impl_;
  im.arena.execute([&] {
    const detail::ProjectedFrame projected =
        detail::project_frame(frame, im.rig.projector, im.max_proj_level);
    for (size_t c = 0; c < im.traces.size(); ++c) {
      ImageF radiance = detail::shade_frame(im.traces[c], projected);
      const ExposureOptions opt{im.settings.noise, im.settings.gamma, im.settings.seed,
                                static_cast<int>(c), frame_index};
      result.cameras[c].frames.push_back(expose(radiance, im.rig.cameras[c].sensor, opt));
      if (im.settings.keep_radiance) result.cameras[c].radiance.push_back(std::move(radiance));
    }
  });
}

std::uint64_t CaptureRenderer::camera_rays() const {
  std::uint64_t n = 0;
  for (const auto& t : impl_->traces) n += t.camera_rays;
  return n;
}

std::uint64_t CaptureRenderer::shadow_rays() const {
  std::uint64_t n = 0;
  for (const auto& t : impl_->traces) n += t.shadow_rays;
  return n;
}

RenderResult render_capture(const Scene& scene, const Rig& rig,
                            const std::vector<FrameSpec>& frames, const RenderSettings& settings) {
  const CaptureRenderer renderer(scene, rig, settings);
  RenderResult result = renderer.start_result();
  for (size_t f = 0; f < frames.size(); ++f)
    renderer.render_frame(static_cast<int>(f), frames[f], result);
  return result;
}

}  // namespace inspect3d::sim
