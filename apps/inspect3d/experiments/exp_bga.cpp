// bga: Song2013 Sec. IV-C / Fig. 16. A board with 72 solder bumps (0.4 mm nominal; each
// bump's true height drawn uniformly in [0.38, 0.42] mm from the seed) is scanned; each bump's
// height is the top of the bump above the board plane fitted locally around it:
//   board: points 0.45-0.65 mm from the bump axis (outside the cap, r <= 0.3 mm, and its
//          shadow), robust plane fit;
//   top:   sphere of the design ball radius fitted (centre only) to the points within 0.2 mm of
//          the axis; height = distance of the sphere's highest point (centre + radius along the
//          board normal) from the board plane. A free-radius fit is reported too: on this small
//          cap (sagitta 76 um) it turns point noise into a height bias (+17 um for 4-step phase
//          at 19 um point noise, +3 um without noise), so it measures the estimator, not the
//          scanner.
// Bump axes are the nominal grid positions (the design data a real inspection has).
#include <cmath>
#include <optional>
#include <random>

#include "exp_common.hpp"
#include "inspect3d/sim/scenes.hpp"

namespace inspect3d::cli {

namespace {

using nlohmann::json;

struct BumpTruth {
  Eigen::Vector2d centre_xy;
  double height_mm = 0;
};

std::vector<BumpTruth> bump_truth(const sim::Scene& scene) {
  const json t = json::parse(scene.truth_json);
  std::vector<BumpTruth> out;
  for (const json& b : t.at("bumps"))
    out.push_back({{b.at("centre_xy")[0].get<double>(), b.at("centre_xy")[1].get<double>()},
                   b.at("height_mm").get<double>()});
  return out;
}

struct BumpPoints {
  std::vector<Eigen::Vector3d> board, cap;
};

std::vector<BumpPoints> gather(const std::vector<Eigen::Vector3d>& pts,
                               const std::vector<BumpTruth>& bumps) {
  constexpr double kBoardIn = 0.45, kBoardOut = 0.65, kCap = 0.2;  // mm, see the file comment
  std::vector<BumpPoints> out(bumps.size());
  for (const Eigen::Vector3d& p : pts)
    for (size_t b = 0; b < bumps.size(); ++b) {
      const double r = (p.head<2>() - bumps[b].centre_xy).norm();
      if (r >= kBoardIn && r <= kBoardOut) out[b].board.push_back(p);
      if (r <= kCap) out[b].cap.push_back(p);
    }
  return out;
}

// Height of one bump, NaN when too few points (e.g. a saturated top that did not decode).
// ball_radius_mm unset: the sphere's radius is fitted too.
double bump_height(const BumpPoints& bp, std::optional<double> ball_radius_mm) {
  if (bp.board.size() < 30 || bp.cap.size() < 20) return std::nan("");
  const exp::PlaneFit board = exp::fit_plane(bp.board);
  const exp::SphereFit top = exp::fit_sphere(bp.cap, 3, 4.0, ball_radius_mm);
  if (!board.ok || !top.ok) return std::nan("");
  return board.signed_distance(top.centre) + top.radius_mm;
}

json bga_family(exp::SceneScanner& sc, const std::string& family, int stream,
                const std::vector<BumpTruth>& bumps, double ball_radius_mm) {
  const SequenceSpec seq = exp::family_sequence(family, sc.rig());
  const exp::Scan s = sc.scan(seq, exp::ScanParams{}, stream);
  const std::vector<BumpPoints> bp = gather(exp::cloud_points(s.cloud), bumps);
  std::vector<double> measured, truth, diff, diff_free;
  json per_bump = json::array();
  for (size_t b = 0; b < bumps.size(); ++b) {
    const double h = bump_height(bp[b], ball_radius_mm);
    const double h_free = bump_height(bp[b], std::nullopt);
    if (std::isfinite(h_free)) diff_free.push_back(h_free - bumps[b].height_mm);
    per_bump.push_back({{"index", b},
                        {"truth_mm", exp::round_to(bumps[b].height_mm, 5)},
                        {"measured_mm", exp::round_to(h, 5)},
                        {"cap_points", bp[b].cap.size()}});
    if (!std::isfinite(h)) continue;
    measured.push_back(h);
    truth.push_back(bumps[b].height_mm);
    diff.push_back(h - bumps[b].height_mm);
  }
  const exp::Summary m = exp::summarize(measured), t = exp::summarize(truth),
                     d = exp::summarize(diff);
  return {{"bumps_measured", m.n},
          {"bumps", bumps.size()},
          {"mean_height_mm", exp::round_to(m.mean, 5)},
          {"std_height_mm", exp::round_to(m.stddev, 5)},
          {"truth_mean_height_mm", exp::round_to(t.mean, 5)},
          {"truth_std_height_mm", exp::round_to(t.stddev, 5)},
          {"error", exp::summary_json(d, "_um", 1e3)},
          {"error_free_radius_fit", exp::summary_json(exp::summarize(diff_free), "_um", 1e3)},
          {"valid_points", s.cloud.count_valid()},
          {"per_bump", per_bump},
          {"status", s.status}};
}

}  // namespace

json run_bga(const ExperimentOptions& o) {
  sim::BgaParams bp;
  if (o.quick) bp.rows = 3, bp.cols = 3, bp.board_size = {6.0, 6.0, 1.2};
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> height(0.38, 0.42);
  bp.bump_heights.resize(static_cast<size_t>(bp.rows * bp.cols));
  for (double& h : bp.bump_heights) h = height(rng);
  const sim::Scene scene = sim::make_bga_scene(bp);
  const std::vector<BumpTruth> bumps = bump_truth(scene);
  // Full-resolution pixels (0.041 mm at 150 mm), window just larger than the bump grid + rings.
  const Rig rig = o.quick ? exp::crop_camera(exp::paper_rig(), 112, 112)
                          : exp::crop_camera(exp::paper_rig(), 320, 288);
  sim::RenderSettings render;
  render.seed = o.seed;
  exp::SceneScanner sc(scene, rig, render, o.progress);
  json fam = json::object();
  const std::vector<std::string> families = {"strip_edge", "gray_phase", "line_shift"};
  for (size_t f = 0; f < families.size(); ++f) {
    fam[families[f]] = bga_family(sc, families[f], static_cast<int>(f), bumps, bp.ball_radius);
    exp::log_line(o, families[f] + ": mean height " + fam[families[f]]["mean_height_mm"].dump() +
                         " mm over " + fam[families[f]]["bumps_measured"].dump() + " bumps");
  }
  return {{"bumps", bumps.size()},
          {"nominal_height_mm", bp.nominal_height},
          {"truth_height_range_mm", {0.38, 0.42}},
          {"ball_radius_mm", bp.ball_radius},
          {"pitch_mm", bp.pitch},
          {"window_px", {rig.cameras[0].device.model.width, rig.cameras[0].device.model.height}},
          {"noise", exp::noise_settings_json(rig, render)},
          {"families", fam},
          {"paper", {{"mean_height_mm", 0.396}, {"std_height_mm", 0.012}, {"bumps", 72}}}};
}

}  // namespace inspect3d::cli
