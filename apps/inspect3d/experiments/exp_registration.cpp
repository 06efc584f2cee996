// inspect3d experiment registration: pairs of neighbouring hand-turned views, the source thrown
// to a uniformly random rotation and a +-50 mm offset, registered back (coarse + ICP) and
// compared with the simulator's truth. Success: rotation error < 0.05 deg and displacement error
// at the source centroid < 0.02 mm. "False trust" counts results reported trustworthy that are
// not successes: the number that must stay at zero.
//
// A part with an exact symmetry (the end cover is 4-fold) has poses that geometry cannot tell
// from the truth: its twins. Each trial is also scored against the nearest twin of the truth
// under the part mesh's exact symmetry (inspect::find_reference_symmetry), as *_up_to_symmetry:
// a trusted twin puts the surface where the truth does (a model or a deviation map built from it
// is the same), but not a print or a defect, so the exact figures stay the headline.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "exp_views.hpp"
#include "experiment.hpp"
#include "inspect3d/cloud/normals.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/core/ply.hpp"
#include "inspect3d/inspect/symmetry.hpp"
#include "inspect3d/register/pairwise.hpp"
#include "inspect3d/sim/mesh_distance.hpp"

namespace inspect3d::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TrialStats {
  std::vector<double> rot_deg, trans_um, coarse_ms, fine_ms;
  int success = 0, trusted = 0, false_trust = 0, trials = 0;
  int success_twin = 0, false_trust_twin = 0;  ///< up to the part's exact symmetry
  std::map<std::string, int> coarse_methods, statuses;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}

json stats_json(const TrialStats& s) {
  return {{"trials", s.trials},
          {"success_rate", s.trials ? static_cast<double>(s.success) / s.trials : 0.0},
          {"trusted_rate", s.trials ? static_cast<double>(s.trusted) / s.trials : 0.0},
          {"false_trust", s.false_trust},
          {"success_rate_up_to_symmetry",
           s.trials ? static_cast<double>(s.success_twin) / s.trials : 0.0},
          {"false_trust_up_to_symmetry", s.false_trust_twin},
          {"median_rotation_error_deg", percentile(s.rot_deg, 0.5)},
          {"p95_rotation_error_deg", percentile(s.rot_deg, 0.95)},
          {"median_translation_error_um", percentile(s.trans_um, 0.5)},
          {"p95_translation_error_um", percentile(s.trans_um, 0.95)},
          {"median_coarse_ms", percentile(s.coarse_ms, 0.5)},
          {"median_fine_ms", percentile(s.fine_ms, 0.5)},
          {"coarse_methods", s.coarse_methods},
          {"statuses", s.statuses}};
}

// The source view thrown to `perturb`: cloud and camera move together, so normals still face
// the (moved) sensor.
reg::View perturbed(const reg::View& v, const Eigen::Isometry3d& perturb) {
  reg::View out = v;
  out.cloud = cloud::transformed(v.cloud, perturb);
  if (out.camera) out.camera->dev_from_world = v.camera->dev_from_world * perturb.inverse();
  return out;
}

void dump_pair_views(const fs::path& dir, const exp::ViewSet& set, int s) {
  for (size_t k = 0; k < set.views.size(); ++k)
    write_ply(dir / ("seq" + std::to_string(s) + "_view" + std::to_string(k) + ".ply"),
              set.views[k].cloud.valid_points());
}

// The pose error to the nearest of the truth and its twins W1 S W0^-1 P^-1, S a symmetry of the
// part (in its own frame, where the group was found).
exp::PoseError twin_error(const Eigen::Isometry3d& estimate, const reg::SymmetryGroup& part_sym,
                          const Eigen::Isometry3d& target_from_part,
                          const Eigen::Isometry3d& part_from_source, const Eigen::Vector3d& at) {
  exp::PoseError best = exp::pose_error(estimate, target_from_part * part_from_source, at);
  for (const Eigen::Isometry3d& S : part_sym.motions) {
    const exp::PoseError e = exp::pose_error(estimate, target_from_part * S * part_from_source, at);
    if (e.rotation_deg < best.rotation_deg) best = e;
  }
  return best;
}

reg::SymmetryGroup part_symmetry(const sim::Scene& scene) {
  const TriangleMesh mesh = scene.merged_mesh();
  return inspect::find_reference_symmetry(mesh, sim::MeshDistance(mesh));
}

json run_part(const exp::PartSpec& spec, const ExperimentOptions& o, json& dump) {
  const int n_views = o.quick ? 10 : 48, sequences = o.quick ? 1 : 2, trials = o.quick ? 6 : 200;
  const sim::Scene scene = exp::part_scene(spec, o);
  const Rig rig = exp::view_rig();
  std::vector<exp::ViewSet> sets;
  for (int s = 0; s < sequences; ++s) {
    sets.push_back(
        exp::hand_turned_views(scene, rig, n_views, o.seed + 100u * s, o.seed * 7u + s, 1));
    for (auto& v : sets.back().views) {
      cloud::NormalParams np;
      np.viewpoint = v.viewpoint();
      cloud::estimate_normals(v.cloud, np);
    }
    if (!o.work_dir.empty()) dump_pair_views(fs::path(o.work_dir) / spec.label(), sets.back(), s);
  }
  if (o.log) *o.log << spec.label() << ": " << sequences << " x " << n_views << " views rendered\n";
  const reg::SymmetryGroup part_sym = part_symmetry(scene);
  reg::PairwiseParams p;
  TrialStats st;
  for (int t = 0; t < trials; ++t) {
    const int s = t % sequences;
    const int k = static_cast<int>((static_cast<unsigned>(t) * 2654435761u + o.seed) %
                                   static_cast<unsigned>(n_views - 1));
    const auto& set = sets[static_cast<size_t>(s)];
    const Eigen::Isometry3d perturb =
        exp::random_rigid(o.seed, static_cast<std::uint64_t>(t), 50.0);
    reg::View source = perturbed(set.views[static_cast<size_t>(k)], perturb);
    reg::View target = set.views[static_cast<size_t>(k + 1)];
    const Eigen::Isometry3d truth = set.world_from_part[static_cast<size_t>(k + 1)] *
                                    set.world_from_part[static_cast<size_t>(k)].inverse() *
                                    perturb.inverse();
    const reg::PairwiseResult r = reg::register_views(source, target, p);
    const exp::PoseError e =
        exp::pose_error(r.result.target_from_source, truth, cloud::centroid(source.cloud));
    const bool ok = e.rotation_deg < 0.05 && e.translation_um < 20.0;
    const exp::PoseError te = twin_error(
        r.result.target_from_source, part_sym, set.world_from_part[static_cast<size_t>(k + 1)],
        set.world_from_part[static_cast<size_t>(k)].inverse() * perturb.inverse(),
        cloud::centroid(source.cloud));
    const bool twin_ok = te.rotation_deg < 0.05 && te.translation_um < 20.0;
    st.trials++;
    count_step(o, "trials");
    st.success += ok;
    st.trusted += r.result.trustworthy();
    st.false_trust += r.result.trustworthy() && !ok;
    st.success_twin += twin_ok;
    st.false_trust_twin += r.result.trustworthy() && !twin_ok;
    st.rot_deg.push_back(e.rotation_deg);
    st.trans_um.push_back(e.translation_um);
    st.coarse_ms.push_back(r.coarse_ms);
    st.fine_ms.push_back(r.fine_ms);
    st.coarse_methods[r.coarse_method]++;
    st.statuses[reg::to_string(r.result.status)]++;
    dump.push_back(
        {{"part", spec.label()},
         {"source", "seq" + std::to_string(s) + "_view" + std::to_string(k) + ".ply"},
         {"target", "seq" + std::to_string(s) + "_view" + std::to_string(k + 1) + ".ply"},
         {"perturbation", json_util::to_json(perturb)},
         {"truth_target_from_source", json_util::to_json(truth)},
         // The outcome, so that false trusts can be found and rerun one by one.
         {"target_from_source", json_util::to_json(r.result.target_from_source)},
         {"status", reg::to_string(r.result.status)},
         {"reason", r.result.reason},
         {"coarse_method", r.coarse_method},
         {"photometric_applied", r.photometric.applied},
         {"condition_ratio", r.result.condition_ratio},
         {"fitness", r.result.fitness},
         {"inlier_rmse_mm", r.result.inlier_rmse_mm},
         {"rotation_error_deg", e.rotation_deg},
         {"translation_error_um", e.translation_um},
         {"success", ok},
         {"twin_rotation_error_deg", te.rotation_deg},
         {"twin_translation_error_um", te.translation_um},
         {"success_up_to_symmetry", twin_ok}});
    if (o.log && (t + 1) % 20 == 0)
      *o.log << "  " << (t + 1) << "/" << trials << " trials, " << st.success << " successes\n";
  }
  json res = stats_json(st);
  res["part_symmetry"] = part_sym.description;
  res["views_per_sequence"] = n_views;
  res["sequences"] = sequences;
  return res;
}

}  // namespace

json run_registration(const ExperimentOptions& o) {
  if (!o.work_dir.empty()) {
    check_output_path(o.work_dir, OutputKind::Directory);
    fs::create_directories(o.work_dir);
  }
  const std::vector<exp::PartSpec> parts = {
      {"bunny", true}, {"bunny", false}, {"end_cover", true}, {"end_cover", false}};
  json res = json::object(), dump = json::array();
  for (const auto& spec : parts) {
    if (!case_selected(o, spec.label())) continue;
    if (!o.work_dir.empty()) fs::create_directories(fs::path(o.work_dir) / spec.label());
    res[spec.label()] = run_part(spec, o, dump);
  }
  if (!o.work_dir.empty())
    write_text_file(fs::path(o.work_dir) / "trials.json", dump.dump(1) + "\n");
  res["success_definition"] =
      "rotation error < 0.05 deg and displacement error at the source "
      "centroid < 0.02 mm, vs the simulator's truth";
  res["perturbation"] = "uniformly random rotation, offset uniform in +-50 mm per axis";
  res["views"] = "neighbouring views of a hand-turned sequence, 640x480, 45 um depth noise";
  return res;
}

}  // namespace inspect3d::cli
