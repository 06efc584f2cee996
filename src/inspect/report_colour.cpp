// The deviation colour map, the band that applies at a point and the coloured deviation cloud
// (docs/inspection-report.md, "Colour map").
#include <algorithm>
#include <cmath>
#include <string>

#include "inspect3d/core/error.hpp"
#include "inspect3d/inspect/report.hpp"

namespace inspect3d::inspect {
namespace {

Rgb lerp(const Rgb& a, const Rgb& b, double t) {
  Rgb out{};
  for (int c = 0; c < 3; ++c)
    out[c] = static_cast<std::uint8_t>(std::lround(a[c] + (double(b[c]) - a[c]) * t));
  return out;
}

double widest_limit(const InspectParams& params) {
  double widest =
      std::max(std::abs(params.tolerance.lower_mm), std::abs(params.tolerance.upper_mm));
  for (const ToleranceRegion& r : params.regions)
    widest = std::max({widest, std::abs(r.tolerance.lower_mm), std::abs(r.tolerance.upper_mm)});
  return widest;
}

}  // namespace

Rgb ColourMap::operator()(double d, const ToleranceBand& band) const {
  if (!std::isfinite(d)) return kNoDeviation;
  if (d > band.upper_mm) {
    // Linear from the limit (yellow) to +range (red); a band reaching past the range (region
    // wider than the default one) saturates at once.
    const double span = range_mm - band.upper_mm;
    const double t = span > 0 ? std::clamp((d - band.upper_mm) / span, 0.0, 1.0) : 1.0;
    return lerp(kAboveStart, kAboveEnd, t);
  }
  if (d < band.lower_mm) {
    const double span = band.lower_mm + range_mm;
    const double t = span > 0 ? std::clamp((band.lower_mm - d) / span, 0.0, 1.0) : 1.0;
    return lerp(kBelowStart, kBelowEnd, t);
  }
  return kInside;
}

ColourMap make_colour_map(const InspectParams& params, const ReportParams& report) {
  const double widest = widest_limit(params);
  ColourMap map;
  map.range_mm = report.colour_range_mm == 0.0 ? 2.0 * widest : report.colour_range_mm;
  if (!std::isfinite(map.range_mm) || !(map.range_mm > widest))
    throw input_error("report params", "colour_range_mm",
                      std::to_string(report.colour_range_mm) +
                          " must be 0 (default) or exceed the widest tolerance limit " +
                          std::to_string(widest) + " mm");
  return map;
}

const ToleranceBand& band_at(const InspectParams& params, const Eigen::Vector3d& p,
                             std::string* region_name) {
  const ToleranceRegion* r = tolerance_region_at(params, p);
  if (region_name != nullptr) *region_name = r ? r->name : std::string();
  return r ? r->tolerance : params.tolerance;
}

PointCloud coloured_deviation_cloud(const InspectionResult& result, const InspectParams& params,
                                    const ColourMap& colours) {
  PointCloud cloud = result.combined;
  const ScalarField* dev = cloud.scalar("deviation");
  cloud.colors.assign(cloud.size(), ColourMap::kNoDeviation);
  if (dev == nullptr) return cloud;
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (!cloud.is_valid(i)) continue;
    const Eigen::Vector3d p = cloud.origin + cloud.positions[i].cast<double>();
    cloud.colors[i] = colours(dev->values[i], band_at(params, p));
  }
  return cloud;
}

}  // namespace inspect3d::inspect
