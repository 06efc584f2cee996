// The inspection experiment's figures: per-run JSON, totals over runs, and a readable table.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "exp_inspection.hpp"

namespace inspect3d::cli::exp {
namespace {

using nlohmann::json;

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1) + 0.5)];
}
double max_of(const std::vector<double>& v) {
  return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end());
}

json defect_json(const DefectScore& d) {
  const Eigen::Vector3d& c = d.placed.centre;
  json j = {{"type", d.placed.type},
            {"at_edge", d.placed.at_edge},
            {"centre_mm", {c.x(), c.y(), c.z()}},
            {"extent_mm", d.placed.extent_mm},
            {"footprint_area_mm2", d.placed.footprint_area_mm2},
            {"truth_peak_um", d.truth.peak_mm * 1000.0},
            {"truth_area_over_tolerance_mm2", d.truth.area_over_tolerance_mm2},
            {"truth_area_over_threshold_mm2", d.truth.area_over_threshold_mm2},
            {"views_seen", d.views_seen},
            {"seen_by_views", d.seen_by},
            {"seen_by_views_aligned_ok", d.seen_aligned_ok},
            {"detectable", d.detectable},
            {"inspectable", d.inspectable},
            {"detected", d.detected}};
  if (!d.detected) {
    j["in_view_artefacts"] = d.in_view_artefacts;
    return j;
  }
  j.update(
      {{"measured_kind", d.kind},
       {"at_twin", d.at_twin},
       {"shared_with_another_truth_defect", d.shared},
       {"part_defects_matched", d.matches},
       {"sightings", d.sightings},
       {"area_mm2", d.area_mm2},
       {"truth_region_centroid_mm",
        {d.truth.region_centroid.x(), d.truth.region_centroid.y(), d.truth.region_centroid.z()}},
       {"centroid_error_mm", d.centroid_error_mm},
       {"centroid_lateral_error_mm", d.centroid_lateral_error_mm},
       {"peak_um", d.peak_mm * 1000.0},
       {"peak_sigma_um", d.peak_sigma_mm * 1000.0},
       {"peak_error_um", d.peak_error_um},
       {"peak_within_goal", d.peak_ok}});
  return j;
}

json score_json(const RunScore& s) {
  return {{"verdict", s.verdict},
          {"part_defects", s.part_defects},
          {"false_defects", s.false_defects},
          {"view_artefacts", s.view_artefacts},
          {"views_ok", s.views_ok},
          {"views", s.views},
          {"views_ok_but_wrong", s.ok_but_wrong},
          {"true_rotation_error_max_deg", max_of(s.rot_deg)},
          {"true_translation_error_max_um", max_of(s.trans_um)},
          {"ms_per_view", s.ms_per_view},
          {"coverage_fraction", s.coverage},
          {"statuses", s.statuses},
          {"view_statuses", s.view_statuses},
          {"wrong_views", s.wrong_views}};
}

// Counts and errors over a set of truth defects.
json defect_totals(const std::vector<const DefectScore*>& ds) {
  int seen = 0, detectable = 0, det_detectable = 0, inspectable = 0, det_inspectable = 0;
  int detected = 0, split = 0, peak_ok = 0, at_twin = 0, shared = 0;
  std::vector<double> cen, lat, peak;
  for (const DefectScore* d : ds) {
    seen += d->views_seen > 0;
    detectable += d->detectable;
    det_detectable += d->detectable && d->detected;
    inspectable += d->inspectable;
    det_inspectable += d->inspectable && d->detected;
    if (!d->detected) continue;
    ++detected;
    split += d->matches > 1;
    at_twin += d->at_twin;
    shared += d->shared;
    peak_ok += d->peak_ok;
    cen.push_back(d->centroid_error_mm);
    lat.push_back(d->centroid_lateral_error_mm);
    peak.push_back(d->peak_error_um);
  }
  return {{"truth_defects", ds.size()},
          {"seen", seen},
          {"detectable", detectable},
          {"detected_of_detectable", det_detectable},
          {"inspectable", inspectable},
          {"detected_of_inspectable", det_inspectable},
          {"detected", detected},
          {"split", split},
          {"detected_at_twin", at_twin},
          {"detected_shared", shared},
          {"centroid_error_max_mm", max_of(cen)},
          {"centroid_error_median_mm", quantile(cen, 0.5)},
          {"centroid_lateral_error_max_mm", max_of(lat)},
          {"peak_error_max_um", max_of(peak)},
          {"peak_error_median_um", quantile(peak, 0.5)},
          {"peak_within_goal", peak_ok}};
}

// Verdicts, false defects, alignment and time over runs.
json run_totals(const std::vector<const PartRun*>& runs) {
  int false_def = 0, false_clean = 0, nc = 0, conf = 0, views = 0, ok = 0, wrong = 0;
  std::vector<double> rot, trans, ms, sigma, coverage;
  for (const PartRun* r : runs) {
    false_def += r->defective.false_defects;
    false_clean += r->clean.false_defects;
    nc += r->defective.verdict == "does_not_conform";
    conf += r->clean.verdict == "conforms";
    sigma.push_back(r->noise_sigma_mm * 1000.0);
    for (const RunScore* s : {&r->defective, &r->clean}) {
      views += s->views;
      ok += s->views_ok;
      wrong += s->ok_but_wrong;
      rot.insert(rot.end(), s->rot_deg.begin(), s->rot_deg.end());
      trans.insert(trans.end(), s->trans_um.begin(), s->trans_um.end());
      ms.push_back(s->ms_per_view);
      coverage.push_back(s->coverage);
    }
  }
  return {{"runs", runs.size()},
          {"false_defects", false_def},
          {"clean_false_defects", false_clean},
          {"defective_does_not_conform", nc},
          {"clean_conforms", conf},
          {"views", views},
          {"views_ok", ok},
          {"views_ok_but_wrong", wrong},
          {"true_rotation_error_max_deg", max_of(rot)},
          {"true_rotation_error_median_deg", quantile(rot, 0.5)},
          {"true_translation_error_max_um", max_of(trans)},
          {"true_translation_error_median_um", quantile(trans, 0.5)},
          {"ms_per_view_median", quantile(ms, 0.5)},
          {"noise_sigma_median_um", quantile(sigma, 0.5)},
          {"coverage_min_fraction", quantile(coverage, 0.0)}};
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

void print_row(std::ostream& out, const std::string& name, const json& s) {
  auto i = [&](const char* k) { return std::to_string(s.at(k).get<int>()); };
  auto d = [&](const char* k, const char* f) {
    return s.at(k).is_number() ? fmt(f, s.at(k).get<double>()) : std::string("-");
  };
  char line[512];
  std::snprintf(line, sizeof line, "%-16s %8s %9s %9s %8s %6s %9s %9s %8s %7s", name.c_str(),
                (i("detected") + "/" + i("truth_defects")).c_str(),
                (i("detected_of_detectable") + "/" + i("detectable")).c_str(),
                (i("detected_of_inspectable") + "/" + i("inspectable")).c_str(),
                d("centroid_error_max_mm", "%.3f").c_str(),
                d("centroid_error_median_mm", "%.3f").c_str(),
                d("peak_error_max_um", "%.1f").c_str(), d("peak_error_median_um", "%.1f").c_str(),
                (i("peak_within_goal") + "/" + i("detected")).c_str(), i("seen").c_str());
  out << line;
  if (s.contains("false_defects"))
    out << "   false " << i("false_defects") << ", clean " << i("clean_false_defects")
        << "; verdicts NC " << i("defective_does_not_conform") << "/" << i("runs") << ", C "
        << i("clean_conforms") << "/" << i("runs") << "; views ok " << i("views_ok") << "/"
        << i("views") << " (" << i("views_ok_but_wrong") << " wrong), max "
        << d("true_rotation_error_max_deg", "%.4f") << " deg "
        << d("true_translation_error_max_um", "%.1f") << " um; " << d("ms_per_view_median", "%.0f")
        << " ms/view";
  out << "\n";
}

}  // namespace

json run_json(const PartRun& run) {
  json defects = json::array();
  for (const DefectScore& d : run.defects) defects.push_back(defect_json(d));
  json j = {{"part", run.part},
            {"case", run.case_name},
            {"seed", run.seed},
            {"noise_sigma_um", run.noise_sigma_mm * 1000.0},
            {"defects", defects},
            {"defective", score_json(run.defective)},
            {"clean", score_json(run.clean)}};
  if (!run.textured) j["reference_symmetry"] = run.reference_symmetry;
  return j;
}

json summary_json(const std::vector<const PartRun*>& runs) {
  std::vector<const DefectScore*> all;
  std::map<std::string, std::vector<const DefectScore*>> by_type;
  for (const PartRun* r : runs)
    for (const DefectScore& d : r->defects) {
      all.push_back(&d);
      by_type[d.placed.type].push_back(&d);
    }
  json s = defect_totals(all);
  s.update(run_totals(runs));
  s["by_type"] = json::object();
  for (const auto& [type, ds] : by_type) s["by_type"][type] = defect_totals(ds);
  return s;
}

void print_table(std::ostream& out, const std::vector<PartRun>& runs) {
  std::map<std::string, std::vector<const PartRun*>> by_part;
  std::vector<const PartRun*> textured, plain;
  for (const PartRun& r : runs) {
    by_part[r.part].push_back(&r);
    (r.textured ? textured : plain).push_back(&r);
  }
  out << "\n                 detected  of detect  of inspec  centroid mm       peak err um  peak ok"
         "    seen\n"
      << "                 /all      -able      -able      max     med     max       med\n";
  for (const auto& [part, rs] : by_part) print_row(out, part, summary_json(rs));
  for (const auto& [name, rs] : {std::pair{"all", &textured}, std::pair{"all plain", &plain}}) {
    if (rs->empty()) continue;
    const json overall = summary_json(*rs);
    print_row(out, name, overall);
    out << "by defect type (" << name << "):\n";
    for (const auto& [type, s] : overall.at("by_type").items()) print_row(out, type, s);
  }
}

}  // namespace inspect3d::cli::exp
