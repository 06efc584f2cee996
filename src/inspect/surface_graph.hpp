#pragma once
// Private to the inspect module: which scan points lie on the same surface next to each other,
// the area each point stands for, and the local mean deviation (defects.hpp explains the rule).
#include <cstdint>
#include <vector>

#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/inspect/defects.hpp"

namespace inspect3d::inspect::detail {

/// Neighbours of point i: adjacency[offsets[i] .. offsets[i + 1]) (compressed rows).
struct SurfaceGraph {
  std::vector<std::uint32_t> offsets;
  std::vector<std::uint32_t> adjacency;
  std::vector<float> area_mm2;  ///< per point; NaN replaced by the median of the finite ones
};

/// Organized: 4/8 grid neighbours on the same surface; unorganized: kd-tree radius neighbours.
[[nodiscard]] SurfaceGraph build_surface_graph(const PointCloud& scan, const DefectParams& p);

/// Local mean deviation and its 1-sigma (sqrt(sum sigma^2) / n) over same-surface neighbours
/// with a finite deviation; NaN where the point itself has none.
struct LocalMean {
  std::vector<float> mean;
  std::vector<float> sigma;
};
[[nodiscard]] LocalMean local_mean(const PointCloud& scan, const SurfaceGraph& graph,
                                   const std::vector<float>& deviation,
                                   const std::vector<float>& sigma, const DefectParams& p);

/// find_defects, also handing back the per-point areas (point_areas) its regions were measured
/// with, so that a caller needing them (measure_view's footprints) does not build the surface
/// graph a second time.
[[nodiscard]] DefectResult find_defects_and_areas(const PointCloud& scan,
                                                  const DeviationResult& deviation,
                                                  const DefectParams& params,
                                                  std::vector<float>& areas);

}  // namespace inspect3d::inspect::detail
