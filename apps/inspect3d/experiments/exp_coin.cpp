// coin: Song2013 Sec. IV-B. A polished-metal coin (albedo 0.15, specular 0.9, roughness
// 0.06) under the paper rig: the mirror direction of the projector reaches the camera over part
// of the face, so those pixels saturate at the default exposure while the rest is dark and of
// low contrast (as the paper's Fig. 10a). Strip edges (the paper's method) are compared with
// Gray + 4-step phase shifting (32 px) and line shifting on the same rendering geometry.
//
// Areas: coin pixels = ground-truth mask (surface seen and lit). A pixel is "saturated" when any
// frame of any of the compared sequences is at DN max there (one pixel set for all families).
// Error: |measured range - true range| along the pixel's camera ray (the measured point and the
// true point lie on the same pixel-centre ray), in um.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "exp_common.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;
// 6 deg saturates about half of the face at the default exposure (0 deg: 94 %, 3: 85 %, 5: 60 %,
// 7: 35 %, 9: 13 %, quick runs), so both areas have enough pixels to compare the methods.
constexpr double kTiltDeg = 6.0;

// The paper rig is symmetric (camera and projector 13.5 deg either side of the normal), so a
// polished face lying flat mirrors the projector straight into the camera everywhere. The coin
// is tilted about the world y axis (the axis normal to the triangulation plane) so that the
// mirror highlight covers only part of the face, as on the paper's coin (its Fig. 10a): the
// rest is seen through the weak diffuse term alone.
Rig tilt_part(const Rig& rig, double tilt_deg) {
  Eigen::Isometry3d part = Eigen::Isometry3d::Identity();
  part.linear() = Eigen::AngleAxisd(tilt_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).matrix();
  Rig out = rig;
  // x_dev = T_dev_world * (T_part * x): viewing the tilted part = viewing the flat one from
  // a rig posed by T_dev_world * T_part.
  for (RigCamera& c : out.cameras) c.device.dev_from_world = c.device.dev_from_world * part;
  out.projector.device.dev_from_world = out.projector.device.dev_from_world * part;
  return out;
}

const std::vector<std::string>& coin_families() {
  static const std::vector<std::string> f = {"strip_edge", "gray_phase", "line_shift"};
  return f;
}

struct Area {
  size_t pixels = 0, valid = 0;
  std::vector<double> errors_mm;
};

json area_json(const Area& a) {
  const exp::Summary e = exp::summarize(a.errors_mm);
  size_t gross = 0;
  for (double v : a.errors_mm) gross += std::abs(v) > 0.1;
  const double n = static_cast<double>(a.pixels);
  return {{"pixels", a.pixels},
          {"valid_fraction", exp::round_to(a.pixels ? a.valid / n : std::nan(""), 4)},
          {"mean_abs_error_um", exp::round_to(e.mean_abs * 1e3, 3)},
          {"median_abs_error_um", exp::round_to(e.median_abs * 1e3, 3)},
          {"rms_error_um", exp::round_to(e.rms * 1e3, 3)},
          {"gross_error_fraction_over_100um",
           exp::round_to(e.n ? static_cast<double>(gross) / e.n : std::nan(""), 4)}};
}

json family_areas(const exp::Scan& s, const std::vector<double>& gt_range, const ImageU8& gt_mask,
                  const ImageU8& saturated, const Eigen::Vector3d& centre) {
  Area in, out;
  for (size_t i = 0; i < gt_range.size(); ++i) {
    if (gt_mask.pixels[i] != 255 || !std::isfinite(gt_range[i])) continue;
    Area& a = saturated.pixels[i] ? in : out;
    ++a.pixels;
    if (!s.cloud.is_valid(i)) continue;
    ++a.valid;
    a.errors_mm.push_back((s.cloud.positions[i].cast<double>() - centre).norm() - gt_range[i]);
  }
  return {{"saturated_area", area_json(in)},
          {"unsaturated_area", area_json(out)},
          {"own_frames_saturated_pixels",
           std::count(s.saturated.pixels.begin(), s.saturated.pixels.end(), 1)},
          {"status", s.status}};
}

// Median DN of the white reference over the coin's unsaturated pixels (how dark the face is).
double median_white_dn(const ImageF& white, const ImageU8& mask, const ImageU8& saturated) {
  std::vector<double> v;
  for (size_t i = 0; i < mask.size(); ++i)
    if (mask.pixels[i] == 255 && !saturated.pixels[i]) v.push_back(white.pixels[i]);
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

json run_coin(const ExperimentOptions& o) {
  const sim::CoinParams cp;
  const sim::Scene scene = sim::make_coin_scene(cp);
  // Full-resolution pixels over a window just larger than the Ø25 coin (0.041 mm / px).
  const Rig paper = tilt_part(exp::paper_rig(), kTiltDeg);
  const Rig rig = o.quick ? exp::bin_camera(paper, 4) : exp::crop_camera(paper, 672, 672);
  sim::RenderSettings render;
  render.seed = o.seed;
  render.rays_per_pixel = o.quick ? 1 : 4;
  exp::SceneScanner sc(scene, rig, render, o.progress);
  const auto& gt = sc.ground_truth();
  const std::vector<double> gt_range = exp::ground_truth_range(gt, rig.cameras[0].device);

  std::vector<exp::Scan> scans;
  ImageU8 saturated(gt.width, gt.height, 0);
  ImageF white;  // gray_phase's white reference frame
  for (size_t f = 0; f < coin_families().size(); ++f) {
    const SequenceSpec seq = exp::family_sequence(coin_families()[f], rig);
    const std::vector<ImageF> frames = sc.render(seq, static_cast<int>(f));
    scans.push_back(sc.reconstruct(frames, seq, exp::ScanParams{}));
    for (size_t i = 0; i < saturated.size(); ++i)
      saturated.pixels[i] |= scans.back().saturated.pixels[i];
    if (coin_families()[f] == "gray_phase") white = frames.at(0);
    exp::log_line(o, coin_families()[f] + ": " + std::to_string(scans.back().cloud.count_valid()) +
                         " points");
  }
  json fam = json::object();
  size_t sat_pixels = 0, coin_pixels = 0;
  for (size_t i = 0; i < saturated.size(); ++i)
    if (gt.mask.pixels[i] == 255) ++coin_pixels, sat_pixels += saturated.pixels[i];
  for (size_t f = 0; f < scans.size(); ++f)
    fam[coin_families()[f]] = family_areas(scans[f], gt_range, gt.mask, saturated,
                                           rig.cameras[0].device.centre_in_world());
  return {
      {"coin_diameter_mm", 2 * cp.radius},
      {"coin_tilt_deg", kTiltDeg},
      {"relief_height_mm", cp.relief_height},
      {"material",
       {{"albedo", cp.material.albedo},
        {"specular", cp.material.specular},
        {"roughness", cp.material.roughness}}},
      {"coin_pixels", coin_pixels},
      {"saturated_fraction", exp::round_to(coin_pixels ? double(sat_pixels) / coin_pixels : 0, 4)},
      {"median_white_dn_unsaturated", median_white_dn(white, gt.mask, saturated)},
      {"saturated_definition", "any frame of any compared sequence at DN max"},
      {"error_definition", "|measured - true| range along the pixel's camera ray"},
      {"noise", exp::noise_settings_json(rig, render)},
      {"families", fam},
      {"paper",
       {{"coated_vs_uncoated_mean_abs_deviation_um", 5.0},
        {"coated_vs_uncoated_std_deviation_um", 7.0}}}};
}

}  // namespace inspect3d::cli
