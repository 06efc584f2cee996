// inspect3d experiment inspection: the whole inspection chain (inspect_views: library alignment,
// deviation, defects, part defects merged over views, verdict) against the simulator's truth.
// Per case (end cover, bunny; textured or plain): the reference built once from the clean CAD
// mesh; per seed, defects at random outside spots (exp_inspection.hpp), a hand-turned sequence of
// the defective part and the same sequence of the clean part, both inspected against it. Scored:
// which truth defects were found, false defects, centroid and peak errors, verdicts, alignment,
// time.
//
// Textured cases: the parts carry the solid speckle print and the reference is a standard library
// of the textured CAD mesh (seed-000 alignment). Plain cases: the same geometry, defects, poses
// and noise seeds without the print, inspected against the CAD mesh itself
// (reference_from_mesh, as `inspect3d inspect --reference part.stl` does): a library of an
// unprinted mesh has no texture to retrieve or match, so a machined part is aligned by geometry
// (FPFH + RANSAC + ICP), up to the reference's own symmetry.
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

using nlohmann::json;
constexpr double kTolerance = 0.05;  // mm, the issue's +-0.05 mm band
constexpr double kMinArea = 2.0;     // mm^2, the smallest defect
constexpr double kSeenRadius = 0.3;  // mm: a view point this close to the centre saw it

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

struct Settings {
  int views = 16, keyframes = 16, seeds = 3;
};

// The experiment's cases, in run order (Experiment::cases lists the same names).
const std::vector<exp::PartSpec>& all_cases() {
  static const std::vector<exp::PartSpec> cases = {
      {"end_cover", true}, {"bunny", true}, {"end_cover", false}, {"bunny", false}};
  return cases;
}

// The JSON key of a case's figures: a textured part keeps the key it had before the plain cases
// came ("end_cover", "bunny"); a plain one is named by its case ("end_cover_plain").
std::string case_key(const exp::PartSpec& spec) { return spec.textured ? spec.part : spec.label(); }

// --case selects cases; without it every case runs, or --quick only end_cover_textured (cheap).
std::vector<exp::PartSpec> selected_cases(const ExperimentOptions& o) {
  std::vector<exp::PartSpec> out;
  for (const exp::PartSpec& c : all_cases()) {
    const bool chosen = o.cases.empty() ? !o.quick || c.label() == "end_cover_textured"
                                        : case_selected(o, c.label());
    if (chosen) out.push_back(c);
  }
  return out;
}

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

// Which views saw each defect: a point of the view, put in the part frame by its TRUE pose,
// lies within kSeenRadius of the centre as the defect moved it.
std::vector<std::vector<int>> views_seeing(const std::vector<reg::View>& views,
                                           const std::vector<exp::PlacedDefect>& defects) {
  std::vector<std::vector<int>> seen(defects.size());
  for (size_t k = 0; k < views.size(); ++k) {
    const reg::View& v = views[k];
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
    for (size_t d = 0; d < defects.size(); ++d)
      if (hit[d]) seen[d].push_back(static_cast<int>(k));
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
  const std::vector<std::vector<int>> seen = views_seeing(views, placed);
  for (size_t k = 0; k < placed.size(); ++k) {
    DefectScore d;
    d.placed = placed[k];
    d.truth = truth[k];
    d.seen_by = seen[k];
    d.views_seen = static_cast<int>(seen[k].size());
    d.detectable = d.views_seen > 0 && std::abs(d.truth.peak_mm) >= 3.0 * run.noise_sigma_mm &&
                   d.placed.footprint_area_mm2 >= kMinArea;
    d.inspectable = d.views_seen > 0 && d.truth.area_over_threshold_mm2 >= kMinArea;
    run.defects.push_back(d);
  }
  const inspect::InspectionResult r = inspect(views, ref);
  run.defective = exp::run_score(r, poses);
  run.reference_symmetry = r.reference_symmetry.description;
  exp::score_defects(r, run);
  std::vector<reg::View> clean_views = render_views(clean, poses, seed);
  const inspect::InspectionResult c = inspect(clean_views, ref);
  run.clean = exp::run_score(c, poses);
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

// The case's reference (a library for a textured part, the CAD mesh for a plain one) and what
// the JSON says about it.
inspect::InspectionReference case_reference(const exp::PartSpec& spec, const sim::Scene& clean,
                                            const Settings& st, json& info) {
  const auto t0 = std::chrono::steady_clock::now();
  inspect::InspectionReference ref = spec.textured
                                         ? library_reference(clean, st)
                                         : inspect::reference_from_mesh(clean.merged_mesh());
  const double build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (spec.textured)
    info = {{"keyframes", ref.library->keyframes.size()},
            {"model_points", ref.library->model.size()},
            {"build_s", build_s}};
  else
    info = {{"kind", ref.kind},
            {"fit_points", ref.fit_cloud.size()},
            {"fit_spacing_mm", inspect::ReferenceParams{}.fit_spacing_mm},
            {"build_s", build_s}};
  return ref;
}

std::vector<PartRun> run_case(const exp::PartSpec& spec, const Settings& st,
                              const ExperimentOptions& o, json& reference_info) {
  const sim::Scene clean = exp::part_scene(spec, o);
  const inspect::InspectionReference ref = case_reference(spec, clean, st, reference_info);
  if (o.log)
    *o.log << spec.label() << ": "
           << (spec.textured ? "library of " + std::to_string(st.keyframes) + " keyframes"
                             : std::string("mesh reference"))
           << " built\n";
  std::vector<PartRun> runs;
  for (int k = 0; k < st.seeds; ++k) {
    runs.push_back(run_seed(clean, ref, st, o.seed + static_cast<unsigned>(k)));
    runs.back().part = case_key(spec);
    runs.back().case_name = spec.label();
    runs.back().textured = spec.textured;
    if (o.log)
      *o.log << "  seed " << runs.back().seed << ": " << runs.back().defective.part_defects
             << " part defects (" << runs.back().defective.false_defects << " false), clean part "
             << runs.back().clean.part_defects << ", views ok " << runs.back().defective.views_ok
             << " + " << runs.back().clean.views_ok << " (" << runs.back().defective.ok_but_wrong
             << " + " << runs.back().clean.ok_but_wrong << " wrong), "
             << runs.back().defective.ms_per_view << " ms/view" << std::endl;
    count_step(o, "seeds");
  }
  if (!spec.textured && !runs.empty()) reference_info["symmetry"] = runs.front().reference_symmetry;
  return runs;
}

json settings_json(const Settings& st, const std::vector<exp::PartSpec>& cases) {
  json names = json::array();
  for (const exp::PartSpec& c : cases) names.push_back(c.label());
  return {{"cases", names},
          {"views_per_sequence", st.views},
          {"library_keyframes", st.keyframes},
          {"seeds", st.seeds},
          {"tolerance_mm", kTolerance},
          {"min_area_mm2", kMinArea},
          {"seen_radius_mm", kSeenRadius},
          {"match_radius_mm", exp::kMatchRadiusMm},
          {"rig", "default rig binned 2 (640x480); textured cases: speckle texture, plain: none"},
          {"reference",
           "textured: library of the textured CAD mesh; plain: the CAD mesh (reference_from_mesh)"},
          {"detectable", "seen, |truth peak| >= 3 x noise sigma, footprint >= 2 mm^2"},
          {"inspectable", "seen, >= 2 mm^2 beyond tolerance + 3 x noise sigma / 5 (5x5 mean)"},
          {"match",
           "same sign, within the match radius of the centre; modulo the reference's "
           "symmetry when views were posed up to it (at_twin)"},
          {"ok_but_wrong", "aligned Ok, true error > 0.1 deg or > 30 um"}};
}

}  // namespace

json run_inspection(const ExperimentOptions& o) {
  Settings st;
  if (o.quick) st = {6, 12, 1};
  const std::vector<exp::PartSpec> cases = selected_cases(o);
  json res = {{"libraries", json::object()},
              {"plain_references", json::object()},
              {"runs", json::array()},
              {"parts", json::object()}};
  std::vector<PartRun> runs;
  for (const exp::PartSpec& c : cases) {
    json info;
    for (PartRun& r : run_case(c, st, o, info)) runs.push_back(std::move(r));
    res[c.textured ? "libraries" : "plain_references"][case_key(c)] = info;
  }
  std::vector<const PartRun*> textured, plain;
  for (const PartRun& r : runs) {
    res["runs"].push_back(exp::run_json(r));
    (r.textured ? textured : plain).push_back(&r);
  }
  for (const exp::PartSpec& c : cases) {
    std::vector<const PartRun*> mine;
    for (const PartRun& r : runs)
      if (r.case_name == c.label()) mine.push_back(&r);
    res["parts"][case_key(c)] = exp::summary_json(mine);
  }
  // "overall" keeps its meaning (the textured parts); the plain parts are summed apart.
  if (!textured.empty()) res["overall"] = exp::summary_json(textured);
  if (!plain.empty()) res["overall_plain"] = exp::summary_json(plain);
  res["settings"] = settings_json(st, cases);
  if (o.log) exp::print_table(*o.log, runs);
  return res;
}

}  // namespace inspect3d::cli
