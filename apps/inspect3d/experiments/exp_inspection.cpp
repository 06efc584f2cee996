// inspect3d experiment inspection: the whole inspection chain (inspect_views: library alignment,
// deviation, defects, part defects merged over views, verdict) against the simulator's truth.
// Per part (end cover, bunny): a library built once from the clean CAD mesh; per seed, defects
// at random outside spots (exp_inspection.hpp), a hand-turned sequence of the defective part and
// the same sequence of the clean part, both inspected against the library. Scored: which truth
// defects were found, false defects, centroid and peak errors, verdicts, alignment, time.
#include "exp_inspection.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "exp_views.hpp"
#include "experiment.hpp"
#include "inspect3d/inspect/pipeline.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/register/library.hpp"
#include "inspect3d/sim/motion.hpp"
#include "inspect3d/sim/view.hpp"

namespace inspect3d::cli {
namespace {

using exp::DefectScore;
using exp::PartRun;
using exp::RunScore;

using nlohmann::json;
constexpr double kTolerance = 0.05;   // mm, the issue's +-0.05 mm band
constexpr double kMinArea = 2.0;      // mm^2, the smallest defect
constexpr double kSeenRadius = 0.3;   // mm: a view point this close to the centre saw it
constexpr double kMatchRadius = 1.5;  // mm (or the defect's own extent, if larger)

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

struct Settings {
  int views = 16, keyframes = 16, seeds = 3;
  std::vector<std::string> parts = {"end_cover", "bunny"};
};

std::vector<reg::View> render_views(const sim::Scene& scene,
                                    const std::vector<Eigen::Isometry3d>& poses, unsigned seed) {
  const Rig rig = exp::view_rig();
  std::vector<reg::View> views;
  for (size_t k = 0; k < poses.size(); ++k) {
    sim::ViewParams vp;
    vp.render.seed = seed * 1000003ull + k;  // the clean and defective runs share the noise
    vp.render.rays_per_pixel = 1;
    reg::View v;
    v.name = "view_" + std::to_string(k);
    v.cloud = sim::render_view(sim::posed_scene(scene, poses[k]), rig, vp);
    v.camera = rig.cameras[0].device;
    v.true_world_from_part = poses[k];
    views.push_back(std::move(v));
  }
  return views;
}

// Median over the views of each view's median "uncertainty" (1-sigma scan noise, mm).
double noise_sigma(const std::vector<reg::View>& views) {
  std::vector<double> medians;
  for (const reg::View& v : views) {
    const ScalarField* u = v.cloud.scalar("uncertainty");
    std::vector<double> s;
    for (size_t i = 0; u && i < v.cloud.size(); ++i)
      if (v.cloud.is_valid(i) && std::isfinite(u->values[i])) s.push_back(u->values[i]);
    if (!s.empty()) medians.push_back(quantile(std::move(s), 0.5));
  }
  return quantile(medians, 0.5);
}

// How many views saw each defect: a point of the view, put in the part frame by its TRUE pose,
// lies within kSeenRadius of the centre as the defect moved it.
std::vector<int> views_seeing(const std::vector<reg::View>& views,
                              const std::vector<exp::PlacedDefect>& defects) {
  std::vector<int> seen(defects.size(), 0);
  for (const reg::View& v : views) {
    const Eigen::Isometry3d part_from_world = v.true_world_from_part->inverse();
    std::vector<bool> hit(defects.size(), false);
    for (size_t i = 0; i < v.cloud.size(); ++i) {
      if (!v.cloud.is_valid(i)) continue;
      const Eigen::Vector3d p =
          part_from_world * (v.cloud.origin + v.cloud.positions[i].cast<double>());
      for (size_t d = 0; d < defects.size(); ++d)
        hit[d] = hit[d] ||
                 (p - (defects[d].centre + defects[d].centre_shift_mm * defects[d].normal)).norm() <
                     kSeenRadius;
    }
    for (size_t d = 0; d < defects.size(); ++d) seen[d] += hit[d];
  }
  return seen;
}

inspect::InspectionResult inspect(std::vector<reg::View>& views,
                                  const inspect::InspectionReference& ref) {
  inspect::InspectParams p;
  p.tolerance = inspect::ToleranceBand::symmetric(kTolerance);
  p.defects.min_area_mm2 = kMinArea;
  return inspect::inspect_views([&](int k) { return std::move(views[static_cast<size_t>(k)]); },
                                static_cast<int>(views.size()), ref, p);
}

RunScore run_score(const inspect::InspectionResult& r) {
  RunScore s;
  s.verdict = inspect::to_string(r.verdict.verdict);
  s.part_defects = static_cast<int>(r.defects.size());
  s.views = static_cast<int>(r.views.size());
  for (const auto& v : r.views) {
    if (v.alignment.result.status != reg::RegistrationStatus::Ok) continue;  // not measured
    ++s.views_ok;
    s.rot_deg.push_back(v.true_rotation_error_deg);
    s.trans_um.push_back(v.true_translation_error_mm * 1000.0);
    // What the inspect pipeline test holds a trusted pose to: beyond it the deviations of a
    // +-0.05 mm band are no longer to be believed.
    s.ok_but_wrong += v.true_rotation_error_deg > 0.1 || v.true_translation_error_mm > 0.03;
  }
  s.ms_per_view = r.wall_ms / std::max(1, s.views);
  s.coverage = r.coverage;
  return s;
}

bool matches(const inspect::PartDefect& pd, const exp::PlacedDefect& t) {
  const bool raised = t.type == "raised_patch";
  return (pd.defect.peak_deviation.value > 0) == raised &&
         (pd.defect.centroid - t.centre).norm() <= std::max(kMatchRadius, t.extent_mm);
}

// Truth defects against the part defects: detection, centroid and peak errors, false defects.
void score_defects(const inspect::InspectionResult& r, PartRun& run) {
  std::vector<bool> used(r.defects.size(), false);
  for (DefectScore& d : run.defects) {
    const inspect::PartDefect* best = nullptr;
    for (size_t k = 0; k < r.defects.size(); ++k) {
      if (!matches(r.defects[k], d.placed)) continue;
      used[k] = true;
      ++d.matches;
      if (!best || r.defects[k].defect.area_mm2 > best->defect.area_mm2) best = &r.defects[k];
    }
    if (!best) continue;
    d.detected = true;
    d.kind = inspect::to_string(best->defect.kind);
    // The defect's centroid is area-weighted over its region on the moved surface: its truth
    // is the same over the truth region (an edge chip's is far from the ball centre).
    d.centroid_error_mm = (best->defect.centroid - d.truth.region_centroid).norm();
    const Eigen::Vector3d e = best->defect.centroid - d.placed.centre;
    d.centroid_lateral_error_mm = (e - e.dot(d.placed.normal) * d.placed.normal).norm();
    d.area_mm2 = best->defect.area_mm2;
    d.sightings = static_cast<int>(best->views.size());
    d.peak_mm = best->defect.peak_deviation.value;
    d.peak_sigma_mm = best->defect.peak_deviation.sigma;
    d.peak_error_um = std::abs(d.peak_mm - d.truth.peak_mm) * 1000.0;
    d.peak_ok = d.peak_error_um <= 5.0 + 50.0 * std::abs(d.truth.peak_mm);  // 5 um + 5 %
  }
  run.defective.false_defects = static_cast<int>(std::count(used.begin(), used.end(), false));
}

PartRun run_seed(const sim::Scene& clean, const inspect::InspectionReference& ref,
                 const Settings& st, unsigned seed) {
  PartRun run;
  run.seed = seed;
  const std::vector<exp::PlacedDefect> placed = exp::place_defects(clean, seed);
  sim::Scene defective = clean;
  std::vector<sim::DefectSpec> specs;
  for (const auto& p : placed) specs.push_back(p.spec);
  sim::apply_defects(defective, specs);
  sim::HandTurnedParams hp;
  hp.views = st.views;
  hp.seed = seed;
  hp.part_centre = clean.merged_mesh().bounds().center().cast<double>();
  const std::vector<Eigen::Isometry3d> poses = sim::hand_turned_poses(hp);
  std::vector<reg::View> views = render_views(defective, poses, seed);
  run.noise_sigma_mm = noise_sigma(views);
  // The defect finder judges 5x5 local means: their 1-sigma is sigma / 5 (defects.hpp).
  const double window = 2.0 * inspect::DefectParams{}.smoothing_radius_px + 1.0;
  const double threshold = kTolerance + 3.0 * run.noise_sigma_mm / window;
  const auto truth = exp::measure_truth(placed, clean.merged_mesh(), defective.merged_mesh(),
                                        kTolerance, threshold);
  const std::vector<int> seen = views_seeing(views, placed);
  for (size_t k = 0; k < placed.size(); ++k) {
    DefectScore d;
    d.placed = placed[k];
    d.truth = truth[k];
    d.views_seen = seen[k];
    d.detectable = seen[k] > 0 && std::abs(d.truth.peak_mm) >= 3.0 * run.noise_sigma_mm &&
                   d.placed.footprint_area_mm2 >= kMinArea;
    d.inspectable = seen[k] > 0 && d.truth.area_over_threshold_mm2 >= kMinArea;
    run.defects.push_back(d);
  }
  const inspect::InspectionResult r = inspect(views, ref);
  run.defective = run_score(r);
  score_defects(r, run);
  std::vector<reg::View> clean_views = render_views(clean, poses, seed);
  const inspect::InspectionResult c = inspect(clean_views, ref);
  run.clean = run_score(c);
  run.clean.false_defects = run.clean.part_defects;
  return run;
}

// The library of the clean CAD mesh: the scans' texture and material, default rig binned 2.
inspect::InspectionReference library_reference(const sim::Scene& clean, const Settings& st) {
  reg::MeshLibraryParams p;
  p.keyframes = st.keyframes;
  p.texture = {sim::SolidTexture::Kind::Speckle};  // what exp::part_scene paints the scans with
  p.material = clean.meshes.front().material.name;
  return inspect::reference_from_library(
      reg::build_library_from_mesh(clean.merged_mesh(), exp::view_rig(), p));
}

std::vector<PartRun> run_part(const std::string& part, const Settings& st,
                              const ExperimentOptions& o, json& library_info) {
  const sim::Scene clean = exp::part_scene({part, true}, o);
  const auto t0 = std::chrono::steady_clock::now();
  const inspect::InspectionReference ref = library_reference(clean, st);
  library_info[part] = {
      {"keyframes", ref.library->keyframes.size()},
      {"model_points", ref.library->model.size()},
      {"build_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  if (o.log) *o.log << part << ": library of " << st.keyframes << " keyframes built\n";
  std::vector<PartRun> runs;
  for (int k = 0; k < st.seeds; ++k) {
    runs.push_back(run_seed(clean, ref, st, o.seed + static_cast<unsigned>(k)));
    runs.back().part = part;
    if (o.log)
      *o.log << "  seed " << runs.back().seed << ": " << runs.back().defective.part_defects
             << " part defects (" << runs.back().defective.false_defects << " false), clean part "
             << runs.back().clean.part_defects << ", " << runs.back().defective.ms_per_view
             << " ms/view" << std::endl;
    count_step(o, "seeds");
  }
  return runs;
}

}  // namespace

json run_inspection(const ExperimentOptions& o) {
  Settings st;
  if (o.quick) st = {6, 12, 1, {"end_cover"}};
  json library_info = json::object();
  std::vector<PartRun> runs;
  for (const std::string& part : st.parts)
    for (PartRun& r : run_part(part, st, o, library_info)) runs.push_back(std::move(r));
  json res = {{"libraries", library_info}, {"runs", json::array()}, {"parts", json::object()}};
  std::vector<const PartRun*> all;
  for (const PartRun& r : runs) {
    res["runs"].push_back(exp::run_json(r));
    all.push_back(&r);
  }
  for (const std::string& part : st.parts) {
    std::vector<const PartRun*> mine;
    for (const PartRun* r : all)
      if (r->part == part) mine.push_back(r);
    res["parts"][part] = exp::summary_json(mine);
  }
  res["overall"] = exp::summary_json(all);
  res["settings"] = {
      {"views_per_sequence", st.views},
      {"library_keyframes", st.keyframes},
      {"seeds", st.seeds},
      {"tolerance_mm", kTolerance},
      {"min_area_mm2", kMinArea},
      {"seen_radius_mm", kSeenRadius},
      {"match_radius_mm", kMatchRadius},
      {"rig", "default rig binned 2 (640x480), speckle texture"},
      {"detectable", "seen, |truth peak| >= 3 x noise sigma, footprint >= 2 mm^2"},
      {"inspectable", "seen, >= 2 mm^2 beyond tolerance + 3 x noise sigma / 5 (5x5 mean)"},
      {"ok_but_wrong", "aligned Ok, true error > 0.1 deg or > 30 um"}};
  if (o.log) exp::print_table(*o.log, runs);
  return res;
}

}  // namespace inspect3d::cli
