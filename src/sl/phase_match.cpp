// Binocular phase matching: the A -> B pass with the left-right check, triangulation with
// first-order uncertainty, the organized cloud and the statistics (sl/phase_match.hpp).
#include "inspect3d/sl/phase_match.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <vector>

#include "phase_match_internal.hpp"

namespace inspect3d::sl {

namespace {

using namespace phase_match_detail;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class PixelOutcome : std::uint8_t {
  Invalid,
  Matched,
  NoCrossing,
  Ambiguous,
  Jump,
  OtherAxis,
  Consistency,
  Geometry,
  Uncertainty,
};

PixelOutcome from_line(LineOutcome o) {
  switch (o) {
    case LineOutcome::Found:
      return PixelOutcome::Matched;
    case LineOutcome::NoCrossing:
      return PixelOutcome::NoCrossing;
    case LineOutcome::Ambiguous:
      return PixelOutcome::Ambiguous;
    case LineOutcome::Jump:
      return PixelOutcome::Jump;
    case LineOutcome::OtherAxis:
      return PixelOutcome::OtherAxis;
  }
  return PixelOutcome::NoCrossing;
}

/// What the per-pixel solve needs, resolved once per call.
struct Setup {
  const PosedDevice* a = nullptr;
  CodeGrid grid_a, grid_b;
  Epipolar a_to_b;
  CameraRays rays_a;
  ImageF back_x, back_y;  ///< B's matches in A; empty when the left-right check is off
  Eigen::Matrix3d world_R_a, world_R_b;
  Eigen::Vector3d centre_a, centre_b;
};

struct PixelPoint {
  Eigen::Vector3d point;
  Eigen::Vector2d uv_b;
  double uncertainty_mm = 0, sigma_match_px = 0, roundtrip_px = 0;
};

/// Midpoint of A's ray (world direction) and B's ray through B's normalized point xn.
std::optional<StereoPoint> intersect(const Setup& s, const Eigen::Vector3d& dir_a,
                                     const Eigen::Vector2d& xn, const StereoParams& sp) {
  const Eigen::Vector3d dir_b = (s.world_R_b * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
  return triangulate_midpoint(s.centre_a, dir_a, s.centre_b, dir_b, sp);
}

// First-order propagation (file comment of sl/phase_match.hpp, "Uncertainty"): sigma of the
// match position s from the two codes' variances and the slope, then through |d t_a / d s|.
void propagate(const Setup& s, const LineMatch& m, const Eigen::Vector3d& dir_a, size_t i,
               const StereoParams& sp, PixelPoint& out) {
  const double h = 0.25 * s.a_to_b.step_n;
  const auto ahead = intersect(s, dir_a, m.xn + h * m.dir_n, sp);
  const auto behind = intersect(s, dir_a, m.xn - h * m.dir_n, sp);
  const double dt_ds = ahead && behind ? std::abs(ahead->t_a - behind->t_a) / (2 * h) : kNaN;
  const double sigma_a = s.grid_a.sigma ? double(s.grid_a.sigma[i]) : kNaN;
  const double sigma_s = std::sqrt(sigma_a * sigma_a + m.var_code) / std::abs(m.slope);
  const PinholeModel& mb = *s.a_to_b.to;
  const double px_per_s = (mb.normalized_to_pixel(mb.distort(m.xn + h * m.dir_n)) -
                           mb.normalized_to_pixel(mb.distort(m.xn - h * m.dir_n)))
                              .norm() /
                          (2 * h);
  out.uncertainty_mm = dt_ds * sigma_s;
  out.sigma_match_px = px_per_s * sigma_s;
}

// One pixel of A. `hint` is the depth of the row's previous match (NaN = none) and is replaced
// by this pixel's when it gives a point.
PixelOutcome solve_pixel(const Setup& s, const PhaseMatchParams& p, int x, int y,
                         SearchScratch& scratch, double& hint, PixelPoint& out) {
  const size_t i = static_cast<size_t>(y) * s.grid_a.width + x;
  const LineMatch m = search_line(s.a_to_b, s.grid_b, s.rays_a.dir(i),
                                  target_at(s.grid_a, i, p.other_axis_tolerance_px, hint), scratch);
  hint = kNaN;
  if (m.outcome != LineOutcome::Found) return from_line(m.outcome);
  out.uv_b = m.uv;
  if (!s.back_x.empty()) {
    const auto back = back_match(s.back_x, s.back_y, m.uv);
    if (!back) return PixelOutcome::Consistency;
    out.roundtrip_px = (*back - Eigen::Vector2d(x, y)).norm();
    if (!(out.roundtrip_px <= p.consistency_px)) return PixelOutcome::Consistency;
  }
  const Eigen::Vector3d dir_a = s.world_R_a * s.rays_a.dir(i);
  const auto hit = intersect(s, dir_a, m.xn, p.stereo);
  if (!hit || !(hit->t_a >= p.min_range_mm && hit->t_a <= p.max_range_mm))
    return PixelOutcome::Geometry;
  propagate(s, m, dir_a, i, p.stereo, out);
  if (p.max_uncertainty_mm > 0 && !(out.uncertainty_mm <= p.max_uncertainty_mm))
    return PixelOutcome::Uncertainty;
  out.point = p.frame == CloudFrame::Camera ? Eigen::Vector3d(s.a->dev_from_world * hit->point)
                                            : hit->point;
  hint = m.depth;
  return PixelOutcome::Matched;
}

Setup make_setup(const ProjectorMap& ma, const ProjectorMap& mb, const PosedDevice& a,
                 const PosedDevice& b, const PhaseMatchParams& p, Axis axis) {
  Setup s;
  s.a = &a;
  const bool other = ma.has_up && ma.has_vp && mb.has_up && mb.has_vp;
  s.grid_a = make_grid(ma, axis, other, p.max_step_px);
  s.grid_b = make_grid(mb, axis, other, p.max_step_px);
  s.a_to_b = make_epipolar(a, b, p);
  s.rays_a = make_camera_rays(a.model, p.threads);
  s.world_R_a = a.dev_from_world.linear().transpose();
  s.world_R_b = b.dev_from_world.linear().transpose();
  s.centre_a = a.centre_in_world();
  s.centre_b = b.centre_in_world();
  if (p.check_consistency)
    match_all(s.grid_b, s.grid_a, make_camera_rays(b.model, p.threads), make_epipolar(b, a, p), p,
              s.back_x, s.back_y);
  return s;
}

/// The organized output cloud, all points invalid, with its scalar fields.
void init_result(PhaseMatchResult& r, int w, int h) {
  r.cloud.resize_organized(w, h);
  for (const char* name : {"texture", "uncertainty", "sigma_match_px", "roundtrip_px"})
    r.cloud.add_scalar(name);
  r.match_x = ImageF(w, h, std::numeric_limits<float>::quiet_NaN());
  r.match_y = r.match_x;
}

std::vector<PixelOutcome> solve_all(const Setup& s, const ProjectorMap& ma,
                                    const PhaseMatchParams& p, PhaseMatchResult& r) {
  std::vector<PixelOutcome> outcome(ma.valid.size(), PixelOutcome::Invalid);
  // Looked up after all are added: add_scalar may move the earlier fields.
  float* tex = r.cloud.scalar("texture")->values.data();
  float* unc = r.cloud.scalar("uncertainty")->values.data();
  float* sig = r.cloud.scalar("sigma_match_px")->values.data();
  float* rt = r.cloud.scalar("roundtrip_px")->values.data();
  const bool have_texture = ma.texture.same_size(ma.width, ma.height);
  for_each_row(ma.height, p.threads, [&](int y, SearchScratch& scratch) {
    double hint = kNaN;
    for (int x = 0; x < ma.width; ++x) {
      const size_t i = static_cast<size_t>(y) * ma.width + x;
      if (!ma.valid.pixels[i]) {
        hint = kNaN;
        continue;
      }
      PixelPoint pt;
      outcome[i] = solve_pixel(s, p, x, y, scratch, hint, pt);
      if (outcome[i] != PixelOutcome::Matched) continue;
      r.cloud.positions[i] = pt.point.cast<float>();
      r.cloud.valid[i] = 1;
      tex[i] = have_texture ? ma.texture.pixels[i] : 0.0f;
      unc[i] = static_cast<float>(pt.uncertainty_mm);
      sig[i] = static_cast<float>(pt.sigma_match_px);
      rt[i] = static_cast<float>(pt.roundtrip_px);
      r.match_x.pixels[i] = static_cast<float>(pt.uv_b.x());
      r.match_y.pixels[i] = static_cast<float>(pt.uv_b.y());
    }
  });
  return outcome;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void count(const std::vector<PixelOutcome>& outcome, PhaseMatchResult& r) {
  PhaseMatchStats& s = r.stats;
  std::vector<double> roundtrip;
  const std::vector<float>& rt = r.cloud.scalar("roundtrip_px")->values;
  for (size_t i = 0; i < outcome.size(); ++i) {
    switch (outcome[i]) {
      case PixelOutcome::Invalid:
        continue;
      case PixelOutcome::Matched:
        ++s.matched;
        break;
      case PixelOutcome::NoCrossing:
        ++s.no_crossing;
        break;
      case PixelOutcome::Ambiguous:
        ++s.ambiguous;
        break;
      case PixelOutcome::Jump:
        ++s.rejected_jump;
        break;
      case PixelOutcome::OtherAxis:
        ++s.rejected_other_axis;
        break;
      case PixelOutcome::Consistency:
        ++s.rejected_consistency;
        break;
      case PixelOutcome::Geometry:
        ++s.rejected_geometry;
        break;
      case PixelOutcome::Uncertainty:
        ++s.rejected_uncertainty;
        break;
    }
    ++s.valid_a;
    if (outcome[i] == PixelOutcome::Matched) roundtrip.push_back(rt[i]);
  }
  s.consistency_median_px = quantile(roundtrip, 0.5);
  s.consistency_p90_px = quantile(roundtrip, 0.9);
}

std::string fraction_text(size_t n, size_t of) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%zu of %zu (%.1f %%)", n, of,
                of ? 100.0 * static_cast<double>(n) / static_cast<double>(of) : 0.0);
  return buf;
}

// Status of a finished match; a failed one keeps no point (they would have wrong depths).
void set_status(const PhaseMatchParams& p, PhaseMatchResult& r) {
  const PhaseMatchStats& s = r.stats;
  if (s.matched == 0 && s.no_crossing == s.valid_a) {
    r.status =
        "no pixel of map_a finds its code on its epipolar line in map_b (no common view "
        "of the coded surface in the depth range?)";
  } else if (static_cast<double>(s.matched) < p.min_matched_fraction * s.valid_a) {
    r.status = "only " + fraction_text(s.matched, s.valid_a) +
               " valid pixels of map_a matched (no crossing " + std::to_string(s.no_crossing) +
               ", left-right " + std::to_string(s.rejected_consistency) + ", geometry " +
               std::to_string(s.rejected_geometry) + ", other axis " +
               std::to_string(s.rejected_other_axis) + ")";
  }
  const size_t crossings = s.matched + s.rejected_other_axis + s.rejected_consistency +
                           s.rejected_geometry + s.rejected_uncertainty;
  if (r.ok() && s.rejected_other_axis > 0 &&
      static_cast<double>(crossings - s.rejected_other_axis) <
          p.min_other_axis_agreement * static_cast<double>(crossings))
    r.status = "the calibration does not fit the codes: the other axis agrees at only " +
               fraction_text(crossings - s.rejected_other_axis, crossings) +
               " crossings (wrong or swapped camera poses?)";
  if (r.ok()) return;
  std::fill(r.cloud.valid.begin(), r.cloud.valid.end(), std::uint8_t{0});
  std::fill(r.cloud.positions.begin(), r.cloud.positions.end(), Eigen::Vector3f::Zero());
}

}  // namespace

PhaseMatchResult match_phase(const ProjectorMap& map_a, const ProjectorMap& map_b,
                             const PosedDevice& cam_a, const PosedDevice& cam_b,
                             const PhaseMatchParams& params) {
  check_map(map_a, cam_a, "map_a");
  check_map(map_b, cam_b, "map_b");
  PhaseMatchResult r;
  init_result(r, map_a.width, map_a.height);
  r.stats.axis = choose_axis(map_a, map_b, cam_a, cam_b, params.axis);
  for (const auto* m : {&map_a, &map_b})
    if (m->count_valid() == 0) {
      r.status = std::string("no valid pixels in ") + (m == &map_a ? "map_a" : "map_b") +
                 (m->status.empty() ? "" : ": " + m->status);
      return r;
    }
  const Setup s = make_setup(map_a, map_b, cam_a, cam_b, params, r.stats.axis);
  count(solve_all(s, map_a, params, r), r);
  set_status(params, r);
  return r;
}

}  // namespace inspect3d::sl
