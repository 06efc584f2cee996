#pragma once
// Stages of inspect_views (pipeline.cpp), separated so each stays small.
#include <chrono>
#include <memory>

#include "inspect3d/inspect/pipeline.hpp"

namespace inspect3d::inspect::detail {

using Clock = std::chrono::steady_clock;
inline double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// Whether a reference-frame point lies in one of the fixture exclusion boxes.
[[nodiscard]] inline bool excluded(const std::vector<Eigen::AlignedBox3d>& boxes,
                                   const Eigen::Vector3d& p) {
  for (const Eigen::AlignedBox3d& b : boxes)
    if (b.contains(p)) return true;
  return false;
}

/// What every view is aligned and measured against, built once per run.
struct PreparedReference {
  const InspectionReference* source = nullptr;
  std::shared_ptr<const reg::IcpTarget> icp_target;  ///< over fit_cloud
  Reference deviation;                               ///< mesh BVH or cloud kd-tree
  reg::View fit_view;           ///< fit_cloud as a view (plain references: geometric coarse target)
  reg::SymmetryGroup symmetry;  ///< of the mesh (empty for clouds or when not searched)
};

[[nodiscard]] PreparedReference prepare_reference(const InspectionReference& ref,
                                                  const InspectParams& params);

/// Aligns one view to the reference (library steps 1-4, or geometry + ICP).
[[nodiscard]] ViewAlignment align_view(reg::View& view, const PreparedReference& ref,
                                       const InspectParams& params);

/// Deviation and defects of one aligned view; fills everything but index/name/alignment.
void measure_view(const reg::View& view, const PreparedReference& ref, const InspectParams& params,
                  ViewInspection& out);

/// Two sightings are one flaw when they deviate the same way and their boxes, grown by `grow_mm`
/// (alignment error + segmentation fringe), overlap.
[[nodiscard]] bool same_flaw(const Defect& a, const Defect& b, double grow_mm);

/// `d` moved by `S` (a symmetry motion): its centroid, and its box as the box of the moved
/// corners.
[[nodiscard]] Defect turned_defect(const Defect& d, const Eigen::Isometry3d& S);

/// Radius around a flaw's centroid in which a view's points say whether it measured the flaw's
/// place: the radius of a disc of the flaw's area, at least 0.5 mm.
[[nodiscard]] double flaw_radius(const Defect& d);

/// Whether `points` measured points with mean deviation `mean` at a flaw's place say the place is
/// clean: enough of them (min_points), their mean inside the band and less than half the flaw's
/// own mean deviation (not a weaker sighting of it).
[[nodiscard]] bool measured_clean(int points, double mean, double flaw_mean,
                                  const ToleranceBand& band, int min_points);

/// Where on the part a view saw its flaws (twin_placement.cpp).
struct ViewPlacement {
  /// The symmetry motion (or the identity) that takes the view's places (reference frame, its own
  /// pose) to the frame all views' sightings are merged in.
  Eigen::Isometry3d part_from_reference = Eigen::Isometry3d::Identity();
  /// false: the view was posed up to the symmetry and no motion was the only consistent choice;
  /// its sightings are merged with no other view's.
  bool decided = true;
};

/// One placement per view. Views with an absolute pose (not modulo_symmetry, or no discrete
/// symmetry) and untrusted views keep the identity. The others, trusted and posed only up to the
/// symmetry, take the motion that alone has the fewest conflicts with what the views placed before
/// them measured (flaws laid where a view measured inside the band, two places of one view laid
/// onto one flaw), then the most sightings laid onto placed flaws; the view that saw most flaws
/// sets the frame when no view has an absolute pose.
[[nodiscard]] std::vector<ViewPlacement> place_views(const std::vector<ViewInspection>& views,
                                                     const reg::SymmetryGroup& symmetry,
                                                     const InspectParams& params);

/// Per-view defects merged into part defects, judged against their bands. The sightings are first
/// laid onto the part by place_views (on a symmetric reference a flaw is then not reported at its
/// twins, nor two flaws at near-twin places as one). Two sightings of one view at different places
/// (not same_flaw) are never one part defect, whatever other views' sightings link them.
[[nodiscard]] std::vector<PartDefect> merge_part_defects(const std::vector<ViewInspection>& views,
                                                         const InspectParams& params,
                                                         const reg::SymmetryGroup& symmetry = {});

/// Moves the defects that more trusted views contradict than confirm into `artefacts` and
/// renumbers the rest (PartDefect::contradicting_views filled for all).
void confirm_across_views(std::vector<PartDefect>& defects, std::vector<PartDefect>& artefacts,
                          const std::vector<ViewInspection>& views, const InspectParams& params);

}  // namespace inspect3d::inspect::detail
