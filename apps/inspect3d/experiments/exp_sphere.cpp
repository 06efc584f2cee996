// sphere: a Ø150 mm matte sphere (apex at the origin) scanned with the paper rig scaled x6
// (~900 mm working distance, ~312 x 234 mm field, same pixels and angles). A sphere is fitted to
// the valid points of each family; reported: fitted radius error, centre error, fit residual RMS
// and the mean |deviation| of the points from the true sphere (what Song2013 quotes for
// its ref. [25]: 0.05 mm average deviation on a 150 mm sphere with Gray code + phase shifting).
#include <cmath>

#include "exp_common.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;

json sphere_family(exp::SceneScanner& sc, const std::string& family, int stream,
                   const sim::SphereParams& truth) {
  const SequenceSpec seq = exp::family_sequence(family, sc.rig());
  const exp::Scan s = sc.scan(seq, exp::ScanParams{}, stream);
  const std::vector<Eigen::Vector3d> pts = exp::cloud_points(s.cloud);
  const exp::SphereFit fit = exp::fit_sphere(pts);
  std::vector<double> dev(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) dev[i] = (pts[i] - truth.centre).norm() - truth.radius;
  const exp::Summary d = exp::summarize(dev);
  size_t lit = 0;
  for (auto m : sc.ground_truth().mask.pixels) lit += m == 255;
  return {{"valid_points", pts.size()},
          {"lit_surface_pixels", lit},
          {"fit_ok", fit.ok},
          {"fitted_radius_mm", exp::round_to(fit.radius_mm, 6)},
          {"radius_error_um", exp::round_to((fit.radius_mm - truth.radius) * 1e3, 3)},
          {"centre_error_um", exp::round_to((fit.centre - truth.centre).norm() * 1e3, 3)},
          {"fit_residual_rms_um", exp::round_to(fit.rms_mm * 1e3, 3)},
          {"fit_inliers", fit.inliers},
          {"deviation_to_true_sphere", exp::summary_json(d, "_um", 1e3)},
          {"status", s.status}};
}

}  // namespace

json run_sphere(const ExperimentOptions& o) {
  const double scale = 6.0;
  const Rig full = exp::scaled_rig(scale);
  const Rig rig = o.quick ? exp::bin_camera(full, 4) : full;
  sim::SphereParams sp;
  sp.radius = 75.0;
  sp.centre = {0.0, 0.0, -75.0};  // apex at the rig's target, as the scene "sphere_d150"
  const sim::Scene scene = sim::make_sphere_scene(sp);
  sim::RenderSettings render;
  render.seed = o.seed;
  render.rays_per_pixel = o.quick ? 1 : 4;
  exp::SceneScanner sc(scene, rig, render, o.progress);
  json fam = json::object();
  const std::vector<std::string> families = {"gray_phase", "strip_edge"};
  for (size_t f = 0; f < families.size(); ++f) {
    fam[families[f]] = sphere_family(sc, families[f], static_cast<int>(f), sp);
    exp::log_line(
        o, families[f] + ": radius error " + fam[families[f]]["radius_error_um"].dump() + " um");
  }
  return {{"sphere_radius_mm", sp.radius},
          {"rig_scale", scale},
          {"working_distance_mm", 150.0 * scale},
          {"noise", exp::noise_settings_json(rig, render)},
          {"families", fam},
          {"paper",
           {{"reference", "Song2013 Sec. II on its ref. [25] (Gray + phase shift)"},
            {"mean_abs_deviation_um", 50.0}}}};
}

}  // namespace inspect3d::cli
