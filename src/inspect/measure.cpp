// Deviation and defects of one aligned view (Qian2021, Sec. 2.4, step 5).
#include <cmath>
#include <limits>

#include "inspect3d/cloud/edges.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "inspect3d/sim/motion.hpp"
#include "pipeline_internal.hpp"
#include "surface_graph.hpp"

namespace inspect3d::inspect::detail {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

void clear_point(DeviationResult& dev, size_t i) {
  if (!std::isfinite(dev.deviation[i])) return;
  dev.deviation[i] = kNaN;
  dev.sigma[i] = kNaN;
  dev.cloud.scalar("deviation")->values[i] = kNaN;
  dev.cloud.scalar("deviation_sigma")->values[i] = kNaN;
  --dev.matched;
}

// Fixtures (exclusion boxes) carry no deviation: they are not the part.
void apply_exclusions(DeviationResult& dev, const std::vector<Eigen::AlignedBox3d>& boxes) {
  if (boxes.empty()) return;
  const PointCloud& c = dev.cloud;
  for (size_t i = 0; i < c.size(); ++i) {
    if (excluded(boxes, c.origin + c.positions[i].cast<double>())) clear_point(dev, i);
  }
}

// The deviation restricted to the points whose band is `region` (nullptr = the default band).
DeviationResult restricted(const DeviationResult& dev, const InspectParams& p,
                           const ToleranceRegion* region) {
  DeviationResult r = dev;
  for (size_t i = 0; i < r.cloud.size(); ++i) {
    if (!std::isfinite(r.deviation[i])) continue;
    const Eigen::Vector3d q = r.cloud.origin + r.cloud.positions[i].cast<double>();
    if (tolerance_region_at(p, q) != region) clear_point(r, i);
  }
  return r;
}

// `areas` (point_areas of the scan, as find_defects_and_areas measured them) do not depend on
// the band: the first segmentation's serve every tolerance region.
void append_defects(DefectResult found, const PointCloud& scan, const std::vector<float>& areas,
                    ViewInspection& out) {
  for (Defect& d : found.defects) {
    DefectFootprint f;
    for (std::uint32_t i : d.points) {
      if (!std::isfinite(areas[i])) continue;
      f.points.push_back(scan.origin + scan.positions[i].cast<double>());
      f.areas.push_back(areas[i]);
    }
    out.footprints.push_back(std::move(f));
    d.points.clear();
    d.points.shrink_to_fit();
    out.defects.push_back(std::move(d));
  }
}

void find_view_defects(const PointCloud& scan, const DeviationResult& dev, const InspectParams& p,
                       ViewInspection& out) {
  DefectParams dp = p.defects;
  std::vector<float> areas;
  if (p.regions.empty()) {
    dp.tolerance = p.tolerance;
    DefectResult r = find_defects_and_areas(scan, dev, dp, areas);
    out.inspected_area_mm2 = r.inspected_area_mm2;
    append_defects(std::move(r), scan, areas, out);
    return;
  }
  // One segmentation per band: a region never merges points judged against different limits.
  for (size_t k = 0; k <= p.regions.size(); ++k) {
    const ToleranceRegion* region = k < p.regions.size() ? &p.regions[k] : nullptr;
    dp.tolerance = region ? region->tolerance : p.tolerance;
    std::vector<float> band_areas;
    DefectResult r = find_defects_and_areas(scan, restricted(dev, p, region), dp, band_areas);
    if (k == 0) areas = std::move(band_areas);
    out.inspected_area_mm2 += r.inspected_area_mm2;
    append_defects(std::move(r), scan, areas, out);
  }
}

void true_pose_error(const reg::View& view, const PreparedReference& ref, ViewInspection& out) {
  if (!ref.source->part_frame || !view.true_world_from_part) return;
  const Eigen::Isometry3d truth = view.true_world_from_part->inverse();  // reference_from_view
  const Eigen::Vector3d c = cloud::centroid(view.cloud);
  // On a symmetric reference the error is that of the estimate's twin nearest to the truth.
  const Eigen::Isometry3d est =
      out.alignment.modulo_symmetry
          ? ref.symmetry.nearest_twin(out.alignment.result.target_from_source, truth)
          : out.alignment.result.target_from_source;
  out.true_rotation_error_deg =
      sim::rotation_angle((est.linear() * truth.linear().transpose())) * 180.0 / M_PI;
  out.true_translation_error_mm = (est * c - truth * c).norm();
}

}  // namespace

void measure_view(const reg::View& view, const PreparedReference& ref, const InspectParams& p,
                  ViewInspection& out) {
  out.points = view.cloud.count_valid();
  true_pose_error(view, ref, out);
  // Only trusted alignments are measured: a deviation from a doubtful pose may be the pose's.
  if (!out.alignment.result.trustworthy()) return;
  PointCloud scan = cloud::transformed(view.cloud, out.alignment.result.target_from_source);
  if (p.edges.margin_px > 0) cloud::remove_edge_points(scan, p.edges);
  const auto t0 = Clock::now();
  DeviationParams dp = p.deviation;
  dp.reference_sigma_mm = std::hypot(dp.reference_sigma_mm, ref.source->reference_sigma_mm);
  DeviationResult dev = compute_deviation(scan, ref.deviation, dp);
  apply_exclusions(dev, ref.source->exclusions);
  out.matched = dev.matched;
  out.deviation_ms = ms_since(t0);
  const auto t1 = Clock::now();
  find_view_defects(scan, dev, p, out);
  out.defects_ms = ms_since(t1);
  out.deviation_cloud = dev.cloud.valid_points();
}

}  // namespace inspect3d::inspect::detail

namespace inspect3d::inspect {

const ToleranceRegion* tolerance_region_at(const InspectParams& params, const Eigen::Vector3d& p) {
  for (const ToleranceRegion& r : params.regions)
    if (r.box.contains(p)) return &r;
  return nullptr;
}

}  // namespace inspect3d::inspect
