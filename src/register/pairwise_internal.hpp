#pragma once
// Steps of register_views (pairwise.cpp) kept in their own files.
#include <optional>
#include <vector>

#include "inspect3d/register/pairwise.hpp"

namespace inspect3d::reg::detail {

/// How a refined pose fits: the fraction of the source on the target's surface (plane distance
/// within the last ICP distance), and the fraction near the target (3 mm) but clearly off its
/// tangent plane (> 4x that distance): geometry that contradicts the pose, where a low surface
/// score may only mean that the pose puts the source where the target saw nothing.
struct NearAxisFit {
  double on = 0, conflict = 0;
};

struct NearAxisOutcome {
  RegistrationResult best;  ///< the best-fitting of the fine pose and the other starts
  double best_score = 0;    ///< its fraction on the surface
  double best_conflict = 0;
  /// Fraction of the source near the target (3 mm) but off its surface under `best`: defects,
  /// outliers (the part of the source the target never saw is not counted).
  double best_misfit = 0;
  std::vector<NearAxisFit> others;  ///< the refined poses that are neither `best` nor its twins
  int starts = 0;                   ///< ICP runs besides the fine pose
};

/// ICP from `fine` turned about the target's near-revolution axis in params.near_axis_starts
/// steps (and the same turns flipped upside down, params.near_axis_flips), and from the coarse
/// runner-up `twin` (each first on 3000 source points; the 4 best distinct poses of those, and any
/// within 0.05 of the best score, refined with the full ICP); the best fit (surface score) of the
/// refined poses and `fine`, and the best one that is neither it nor its twin under the exact
/// symmetries.
[[nodiscard]] NearAxisOutcome best_about_near_axis(const PointCloud& source,
                                                   const IcpTarget& target,
                                                   const RegistrationResult& fine,
                                                   const std::optional<Eigen::Isometry3d>& twin,
                                                   const PairwiseParams& params);

}  // namespace inspect3d::reg::detail
