#include "inspect_run.hpp"

#include <cstdio>
#include <iostream>

#include "inspect3d/core/atomic_file.hpp"
#include "inspect3d/core/error.hpp"
#include "inspect3d/core/format.hpp"
#include "inspect3d/core/json_util.hpp"
#include "inspect3d/inspect/reference.hpp"
#include "inspect3d/inspect/report.hpp"
#include "inspect3d/inspect/tolerance_file.hpp"
#include "inspect3d/register/view.hpp"

namespace inspect3d::cli {
namespace {

namespace fs = std::filesystem;

struct ScanItem {
  fs::path path;
  std::optional<Eigen::Isometry3d> world_from_part;  ///< from a sequence's poses.json
};

// A hand-turned sequence directory (poses.json, simulate --motion) stands for its views, in
// order, with their true poses; anything else is one view.
std::vector<ScanItem> expand_scans(const std::vector<std::string>& scans) {
  std::vector<ScanItem> items;
  for (const std::string& s : scans) {
    const fs::path p(s);
    std::error_code ec;
    if (!(fs::is_directory(p, ec) && fs::exists(p / "poses.json", ec))) {
      items.push_back({p, std::nullopt});
      continue;
    }
    const fs::path poses = p / "poses.json";
    const nlohmann::json j = json_util::load_file(poses);
    const nlohmann::json& views = json_util::member(j, "views", poses.string(), "");
    if (!views.is_array() || views.empty())
      throw input_error(poses.string(), "views", "expected a non-empty array");
    for (size_t k = 0; k < views.size(); ++k) {
      const std::string f = "views[" + std::to_string(k) + "]";
      const std::string name = json_util::string(
          json_util::member(views[k], "name", poses.string(), f), poses.string(), f + ".name");
      items.push_back(
          {p / name, json_util::rigid_transform(
                         json_util::member(views[k], "world_from_part", poses.string(), f),
                         poses.string(), f + ".world_from_part")});
    }
  }
  return items;
}

double extent_mm(const PointCloud& c) {
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.is_valid(i) && c.positions[i].allFinite())
      box.extend(c.origin + c.positions[i].cast<double>());
  return box.isEmpty() ? 0.0 : box.diagonal().norm();
}

// A view much larger or smaller than its reference is in other units: say so before aligning.
void check_units(const reg::View& v, double reference_extent_mm) {
  const double e = extent_mm(v.cloud);
  const double ratio = e / reference_extent_mm;
  if (ratio > 20.0 || ratio < 1.0 / 200.0)
    throw InputError(v.name + ": the scan spans " + format_number(e, 3) + " mm but the reference " +
                     format_number(reference_extent_mm, 3) +
                     " mm: different units? (--scale / --reference-scale 1000 for metres)");
}

void print_progress(const inspect::ViewInspection& v, int total) {
  const auto& a = v.alignment;
  std::fprintf(stderr, "  view %d/%d %s: %s%s, %zu defect(s), %.0f ms\n", v.index + 1, total,
               v.name.c_str(), reg::to_string(a.result.status),
               a.keyframe_id >= 0 ? (" via keyframe " + std::to_string(a.keyframe_id)).c_str() : "",
               v.defects.size(), a.coarse_ms + a.fine_ms + v.deviation_ms + v.defects_ms);
}

// Views that have a pose at all (not Failed, not LowOverlap): without one nothing is inspected.
void require_some_alignment(const inspect::InspectionResult& r) {
  for (const auto& v : r.views) {
    const auto s = v.alignment.result.status;
    if (s != reg::RegistrationStatus::Failed && s != reg::RegistrationStatus::LowOverlap) return;
  }
  const auto& first = r.views.front().alignment.result;
  throw InputError("could not inspect: no view could be aligned to the reference (" +
                   r.views.front().name + ": " + reg::to_string(first.status) + ", " +
                   first.reason + ")");
}

}  // namespace

int inspect_and_report(const std::function<reg::View(int)>& load, int count,
                       const inspect::InspectionReference& reference,
                       const inspect::InspectParams& params, const fs::path& out, bool quiet,
                       const std::string& shown_out) {
  inspect::ProgressFn progress;
  if (!quiet) progress = print_progress;
  const inspect::InspectionResult r =
      inspect::inspect_views(load, count, reference, params, progress);
  require_some_alignment(r);
  write_directory_atomically(
      out, [&](const fs::path& tmp) { (void)inspect::write_report(tmp, r, reference, params); });
  std::cout << "verdict: " << inspect::to_string(r.verdict.verdict) << " (" << r.verdict.reason
            << "); " << r.defects.size() << " defect(s) over " << r.views.size() << " view(s), "
            << static_cast<int>(r.wall_ms) << " ms\nreport: " << shown_out << "/report.html\n";
  return r.verdict.verdict == inspect::Verdict::Conforms ? 0 : 1;
}

int run_inspect(const InspectOptions& o) {
  std::vector<fs::path> inputs{o.reference};
  for (const auto& s : o.scans) inputs.emplace_back(s);
  if (!o.tolerance_file.empty()) inputs.emplace_back(o.tolerance_file);
  check_output_path(o.out, OutputKind::Directory, inputs);
  inspect::InspectParams ip;
  ip.tolerance = inspect::ToleranceBand::symmetric(o.tolerance_mm);
  inspect::ReferenceParams rp;
  if (!o.tolerance_file.empty()) {
    const inspect::TolerancePlan plan = inspect::read_tolerance_plan(o.tolerance_file);
    if (plan.tolerance) ip.tolerance = *plan.tolerance;
    ip.regions = plan.regions;
    rp.exclusions = plan.exclusions;
  }
  ip.defects.min_area_mm2 = o.min_area_mm2;
  ip.min_coverage = o.min_coverage;
  ip.deviation.scan_sigma_mm = o.scan_sigma_mm;
  rp.scale = o.reference_scale;
  rp.scanned_reference_sigma_mm = o.reference_sigma_mm;
  rp.step_chordal_mm = o.step_chordal_mm;
  const std::vector<ScanItem> items = expand_scans(o.scans);
  const inspect::InspectionReference ref = inspect::load_reference(o.reference, rp);
  const double ref_extent = extent_mm(ref.fit_cloud);
  reg::ViewLoadParams lp;
  lp.scale = o.scan_scale;
  auto load = [&](int k) {
    const ScanItem& item = items[static_cast<size_t>(k)];
    reg::View v = reg::load_view(item.path, lp);
    if (item.world_from_part) v.true_world_from_part = item.world_from_part;
    check_units(v, ref_extent);
    return v;
  };
  if (!o.quiet)
    std::fprintf(stderr, "inspecting %zu view(s) against %s (%s)\n", items.size(),
                 o.reference.c_str(), ref.kind.c_str());
  return inspect_and_report(load, static_cast<int>(items.size()), ref, ip, o.out, o.quiet, o.out);
}

}  // namespace inspect3d::cli
