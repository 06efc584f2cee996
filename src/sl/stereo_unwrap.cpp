// stereo_unwrap(): input checks, the precomputed geometry, the global pass, the ADC passes and
// the ProjectorMap of the main camera (method: include/inspect3d/sl/stereo_unwrap.hpp).
#include "inspect3d/sl/stereo_unwrap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "sl/decode_common.hpp"
#include "sl/stereo_unwrap_internal.hpp"

namespace inspect3d::sl {

namespace {

constexpr double kTwoPi = 6.283185307179586476925;

std::string camera_field(size_t i) { return "phases[" + std::to_string(i) + "]"; }

void check_inputs(const std::vector<WrappedPhase>& phases, const Rig& rig,
                  const StereoUnwrapParams& p) {
  const std::string where = "stereo_unwrap";
  if (phases.size() < 2)
    throw input_error(where, "phases",
                      std::to_string(phases.size()) + " camera(s); stereo unwrapping needs >= 2");
  if (phases.size() != rig.cameras.size())
    throw input_error(where, "phases",
                      std::to_string(phases.size()) + " phase maps for " +
                          std::to_string(rig.cameras.size()) + " rig cameras");
  if (p.main_camera < 0 || p.main_camera >= static_cast<int>(phases.size()))
    throw input_error(where, "params.main_camera", std::to_string(p.main_camera));
  if (!(p.z_min_mm > 0 && p.z_max_mm > p.z_min_mm && std::isfinite(p.z_max_mm)))
    throw input_error(where, "params.z_min_mm/z_max_mm",
                      "[" + format_number(p.z_min_mm) + ", " + format_number(p.z_max_mm) +
                          "] is not a depth range (need 0 < z_min < z_max)");
  if (!(p.phase_tolerance_rad > 0))
    throw input_error(where, "params.phase_tolerance_rad", format_number(p.phase_tolerance_rad));
  const WrappedPhase& m = phases[p.main_camera];
  for (size_t i = 0; i < phases.size(); ++i) {
    const WrappedPhase& c = phases[i];
    const PinholeModel& model = rig.cameras[i].device.model;
    if (c.width != model.width || c.height != model.height || c.phase.width != c.width ||
        c.phase.height != c.height || c.valid.width != c.width || c.valid.height != c.height)
      throw input_error(where, camera_field(i),
                        std::to_string(c.width) + "x" + std::to_string(c.height) +
                            " phase map for camera '" + rig.cameras[i].name + "' of " +
                            std::to_string(model.width) + "x" + std::to_string(model.height));
    if (c.axis != m.axis || c.period_px != m.period_px || !(c.period_px > 0))
      throw input_error(where, camera_field(i),
                        "period " + format_number(c.period_px) +
                            " px / axis differ from the "
                            "main camera's (" +
                            format_number(m.period_px) +
                            " px): the cameras must see the same sequence");
  }
}

detail::UnwrapGeometry make_geometry(const std::vector<WrappedPhase>& phases, const Rig& rig,
                                     const StereoUnwrapParams& p) {
  detail::UnwrapGeometry g(rig.projector.device.model, p.triangulation);
  const RigCamera& main = rig.cameras[p.main_camera];
  g.main = &phases[p.main_camera];
  g.rays = make_camera_rays(main.device.model);
  const Eigen::Isometry3d world_from_main = main.device.dev_from_world.inverse();
  const Eigen::Isometry3d proj_from_main = rig.projector.device.dev_from_world * world_from_main;
  g.proj_R_main = proj_from_main.linear();
  g.main_in_proj = proj_from_main.translation();
  g.axis_x = g.main->axis == Axis::X;
  g.period_px = g.main->period_px;
  g.extent_px = g.axis_x ? rig.projector.device.model.width : rig.projector.device.model.height;
  for (size_t i = 0; i < phases.size(); ++i) {
    if (static_cast<int>(i) == p.main_camera) continue;
    const Eigen::Isometry3d c_from_main = rig.cameras[i].device.dev_from_world * world_from_main;
    g.checks.push_back({c_from_main.linear(), c_from_main.translation(),
                        &rig.cameras[i].device.model, &phases[i]});
  }
  g.tolerance_rad = p.phase_tolerance_rad;
  g.score_floor_rad = std::clamp(p.score_floor_rad, 0.0, p.phase_tolerance_rad);
  g.need_agreeing = std::clamp(p.min_agreeing_cameras, 1, static_cast<int>(g.checks.size()));
  g.ambiguity_ratio = p.ambiguity_ratio;
  return g;
}

/// The main camera's ProjectorMap from the accepted orders: u = (phi / 2 pi + k) p,
/// sigma_u = sigma_phi p / 2 pi.
ProjectorMap make_map(const WrappedPhase& m, const detail::PassOutput& pass) {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  ProjectorMap map;
  map.width = m.width;
  map.height = m.height;
  map.has_up = m.axis == Axis::X;
  map.has_vp = !map.has_up;
  map.up = ImageF(m.width, m.height, kNaN);
  map.vp = ImageF(m.width, m.height, kNaN);
  map.sigma_up = ImageF(m.width, m.height, kNaN);
  map.sigma_vp = ImageF(m.width, m.height, kNaN);
  map.valid = ImageU8(m.width, m.height, 0);
  map.texture = m.mean;
  map.modulation = m.modulation;
  ImageF& u = map.has_up ? map.up : map.vp;
  ImageF& s = map.has_up ? map.sigma_up : map.sigma_vp;
  for (size_t i = 0; i < m.phase.pixels.size(); ++i) {
    const int k = pass.order.pixels[i];
    if (k == kNoFringeOrder) continue;
    u.pixels[i] = static_cast<float>((m.phase.pixels[i] / kTwoPi + k) * m.period_px);
    s.pixels[i] = static_cast<float>(m.sigma_phase.pixels[i] * m.period_px / kTwoPi);
    map.valid.pixels[i] = 1;
  }
  if (map.count_valid() == 0) map.status = "no valid pixels (stereo unwrapping accepted none)";
  return map;
}

StereoUnwrapResult unwrap_all(const std::vector<WrappedPhase>& phases, const Rig& rig,
                              const StereoUnwrapParams& p) {
  check_inputs(phases, rig, p);
  const detail::UnwrapGeometry g = make_geometry(phases, rig, p);
  const int w = g.main->width, h = g.main->height;
  StereoUnwrapResult r;
  detail::DepthConstraint dc = detail::global_constraint(w, h, p.z_min_mm, p.z_max_mm);
  detail::PassOutput pass = detail::run_pass(g, dc);
  r.passes.push_back(pass.stats);
  const int adc_passes = p.adc.enabled ? std::max(0, p.adc.passes) : 0;
  for (int i = 0; i < adc_passes && pass.stats.unwrapped > 0; ++i) {
    dc = detail::adaptive_constraint(pass, p.adc, p.z_min_mm, p.z_max_mm);
    pass = detail::run_pass(g, dc);
    r.passes.push_back(pass.stats);
  }
  r.z_lo_mm = std::move(dc.z_lo);
  r.z_hi_mm = std::move(dc.z_hi);
  r.map = make_map(*g.main, pass);
  r.fringe_order = std::move(pass.order);
  r.depth_mm = std::move(pass.depth_mm);
  r.score_rad = std::move(pass.score_rad);
  if (g.main->status.size() && pass.stats.phase_valid == 0)
    r.status = "main camera phase: " + g.main->status;
  else if (pass.stats.unwrapped == 0)
    r.status = "no pixel unwrapped (" + std::to_string(pass.stats.no_candidate) +
               " without a consistent candidate, " + std::to_string(pass.stats.ambiguous) +
               " ambiguous)";
  return r;
}

}  // namespace

StereoUnwrapResult stereo_unwrap(const std::vector<WrappedPhase>& phases, const Rig& rig,
                                 const StereoUnwrapParams& params) {
  return detail::run_with_threads(params.threads, [&] { return unwrap_all(phases, rig, params); });
}

}  // namespace inspect3d::sl
