// The inspection experiment's scores: a run's views and part defects against the simulator's
// truth (true poses, the placed defects), up to the reference's symmetry where the views were
// posed only up to it (a plain symmetric part).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "exp_inspection.hpp"

namespace inspect3d::cli::exp {
namespace {

using nlohmann::json;

// The axis (part frame) of the rotation that takes a wrong pose's twin nearest to the truth onto
// the truth, and its angle to the reference's symmetry axis (deg; only when it has one): a flip of
// a symmetric part turns about an axis across its own.
json wrong_pose_axis(const inspect::ViewInspection& v, const inspect::InspectionResult& r,
                     const Eigen::Isometry3d& world_from_part) {
  const Eigen::Isometry3d truth = world_from_part.inverse();  // reference_from_view
  Eigen::Isometry3d est = v.alignment.result.target_from_source;
  if (v.alignment.modulo_symmetry) est = r.reference_symmetry.nearest_twin(est, truth);
  const Eigen::AngleAxisd d(est.linear() * truth.linear().transpose());
  json j = {{"error_axis_in_part", {d.axis().x(), d.axis().y(), d.axis().z()}}};
  std::optional<Eigen::Vector3d> sym;
  if (r.reference_symmetry.near_revolution_axis)
    sym = r.reference_symmetry.near_revolution_axis->direction;
  if (r.reference_symmetry.continuous_axis) sym = r.reference_symmetry.continuous_axis->direction;
  if (sym)
    j["error_axis_to_symmetry_axis_deg"] = std::acos(std::abs(d.axis().dot(*sym))) * 180.0 / M_PI;
  return j;
}

}  // namespace

RunScore run_score(const inspect::InspectionResult& r,
                   const std::vector<Eigen::Isometry3d>& world_from_part) {
  RunScore s;
  s.verdict = inspect::to_string(r.verdict.verdict);
  s.part_defects = static_cast<int>(r.defects.size());
  s.view_artefacts = static_cast<int>(r.view_artefacts.size());
  s.views = static_cast<int>(r.views.size());
  for (const auto& v : r.views) {
    const std::string status = reg::to_string(v.alignment.result.status);
    s.statuses[status] = s.statuses.value(status, 0) + 1;
    s.view_statuses.push_back(status);
    if (v.alignment.result.status != reg::RegistrationStatus::Ok) continue;  // not measured
    ++s.views_ok;
    s.rot_deg.push_back(v.true_rotation_error_deg);
    s.trans_um.push_back(v.true_translation_error_mm * 1000.0);
    // What the inspect pipeline test holds a trusted pose to: beyond it the deviations of a
    // +-0.05 mm band are no longer to be believed.
    if (!(v.true_rotation_error_deg > 0.1 || v.true_translation_error_mm > 0.03)) continue;
    ++s.ok_but_wrong;
    json w = wrong_pose_axis(v, r, world_from_part[static_cast<size_t>(v.index)]);
    w.update({{"view", v.index},
              {"method", v.alignment.method},
              {"modulo_symmetry", v.alignment.modulo_symmetry},
              {"rotation_error_deg", v.true_rotation_error_deg},
              {"translation_error_um", v.true_translation_error_mm * 1000.0},
              {"fitness", v.alignment.result.fitness},
              {"inlier_rmse_mm", v.alignment.result.inlier_rmse_mm},
              {"condition_ratio", v.alignment.result.condition_ratio}});
    s.wrong_views.push_back(w);
  }
  s.ms_per_view = r.wall_ms / std::max(1, s.views);
  s.coverage = r.coverage;
  return s;
}

namespace {

// The places a part defect may stand for: its centroid, and when views were posed only up to the
// reference's symmetry (a plain symmetric part) its twins too: the part looks the same from
// each, so a defect is located only up to the symmetry (pipeline.hpp, modulo_symmetry).
std::vector<Eigen::Vector3d> defect_places(const inspect::PartDefect& pd,
                                           const std::vector<Eigen::Isometry3d>& twins) {
  std::vector<Eigen::Vector3d> places = {pd.defect.centroid};
  for (const Eigen::Isometry3d& s : twins) places.push_back(s * pd.defect.centroid);
  return places;
}

// The place of `pd` nearest to `t`'s centre when it matches `t` (same sign, within max(1.5 mm,
// the defect's extent)); nullopt otherwise.
std::optional<Eigen::Vector3d> match_place(const inspect::PartDefect& pd,
                                           const exp::PlacedDefect& t,
                                           const std::vector<Eigen::Isometry3d>& twins) {
  const bool raised = t.type == "raised_patch";
  if ((pd.defect.peak_deviation.value > 0) != raised) return std::nullopt;
  std::optional<Eigen::Vector3d> best;
  for (const Eigen::Vector3d& c : defect_places(pd, twins))
    if ((c - t.centre).norm() <= std::max(kMatchRadiusMm, t.extent_mm) &&
        (!best || (c - t.centre).norm() < (*best - t.centre).norm()))
      best = c;
  return best;
}

// The symmetry motions a part defect's place is taken modulo: those of the reference when some
// view was posed up to them, none otherwise (the textured cases' library poses are absolute).
std::vector<Eigen::Isometry3d> twin_motions(const inspect::InspectionResult& r) {
  for (const auto& v : r.views)
    if (v.alignment.modulo_symmetry) return r.reference_symmetry.motions;
  return {};
}

}  // namespace

// Truth defects against the part defects: detection, centroid and peak errors, false defects.
void score_defects(const inspect::InspectionResult& r, PartRun& run) {
  const std::vector<Eigen::Isometry3d> twins = twin_motions(r);
  std::vector<bool> used(r.defects.size(), false);
  std::vector<int> best_of(r.defects.size(), 0);  // truth defects whose best match it is
  for (DefectScore& d : run.defects) {
    for (int v : d.seen_by)
      d.seen_aligned_ok += r.views[static_cast<size_t>(v)].alignment.result.trustworthy();
    const inspect::PartDefect* best = nullptr;
    Eigen::Vector3d place = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < r.defects.size(); ++k) {
      const std::optional<Eigen::Vector3d> at = match_place(r.defects[k], d.placed, twins);
      if (!at) continue;
      used[k] = true;
      ++d.matches;
      if (!best || r.defects[k].defect.area_mm2 > best->defect.area_mm2) {
        best = &r.defects[k];
        place = *at;
      }
    }
    if (!best) {
      for (const inspect::PartDefect& a : r.view_artefacts)
        d.in_view_artefacts = d.in_view_artefacts || match_place(a, d.placed, twins).has_value();
      continue;
    }
    d.detected = true;
    d.best_part_defect = static_cast<int>(best - r.defects.data());
    ++best_of[static_cast<size_t>(d.best_part_defect)];
    d.at_twin = (place - best->defect.centroid).norm() > 1e-9;
    d.kind = inspect::to_string(best->defect.kind);
    // The defect's centroid is area-weighted over its region on the moved surface: its truth
    // is the same over the truth region (an edge chip's is far from the ball centre).
    d.centroid_error_mm = (place - d.truth.region_centroid).norm();
    const Eigen::Vector3d e = place - d.placed.centre;
    d.centroid_lateral_error_mm = (e - e.dot(d.placed.normal) * d.placed.normal).norm();
    d.area_mm2 = best->defect.area_mm2;
    d.sightings = static_cast<int>(best->views.size());
    d.peak_mm = best->defect.peak_deviation.value;
    d.peak_sigma_mm = best->defect.peak_deviation.sigma;
    d.peak_error_um = std::abs(d.peak_mm - d.truth.peak_mm) * 1000.0;
    d.peak_ok = d.peak_error_um <= 5.0 + 50.0 * std::abs(d.truth.peak_mm);  // 5 um + 5 %
  }
  run.defective.false_defects = static_cast<int>(std::count(used.begin(), used.end(), false));
  for (DefectScore& d : run.defects)
    d.shared = d.detected && best_of[static_cast<size_t>(d.best_part_defect)] > 1;
}

}  // namespace inspect3d::cli::exp
