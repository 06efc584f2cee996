#pragma once
// Coarse pose of a view of a turned part from the part's revolution axis and its profile.
//
// The rim and the underside of a turned part (a cover, a flange, a shaft) look alike everywhere
// around it: FPFH finds no distinctive match there and geometric coarse registration fails. But
// such a view still shows the part's axis (revolution_axis.hpp), and the target's axis is known
// (found on a CAD mesh, inspect/symmetry.hpp, or estimated from a target view). Laying the view's
// axis onto the target's leaves the offset along the axis, the direction of the axis (which end
// is up) and the turn about it free. The offset and the direction are found by sliding the view's
// profile (distance along the axis, distance from it) along the target's; the turn is left to
// the near-axis starts of register_views, which try every turn and call the pose Ambiguous when
// the features that break the symmetry do not decide it.
#include <optional>

#include "inspect3d/core/point_cloud.hpp"
#include "inspect3d/register/result.hpp"
#include "inspect3d/register/symmetry.hpp"

namespace inspect3d::reg {

struct AxisCoarseParams {
  /// Cell size of the (axial, radial) profile images, mm: a few times the scan noise (45 um) and
  /// small against the part's steps and chamfers (~1 mm on the end cover).
  double bin_mm = 0.25;
  /// Every k-th usable point, at most this many, from each cloud.
  int max_source_points = 20000;
  int max_target_points = 200000;
  /// The best offset must put at least this fraction of the view's profile on the target's.
  double min_score = 0.6;
  /// An answer far from the best (the other axis direction, or an offset > 2 mm away) that
  /// scores at least this fraction of the best is returned as `runner_up`.
  double runner_up_ratio = 0.9;
};

struct AxisCoarseResult {
  /// The view's axis on the target's, at the best offset and direction; the turn about the axis
  /// is arbitrary. Ok or Failed (with the reason); fitness = the profile score.
  RegistrationResult registration;
  double best_score = 0.0;    ///< fraction of the view's profile cells on the target's
  double second_score = 0.0;  ///< of the best answer far from it (0 when none)
  std::optional<Eigen::Isometry3d> runner_up;  ///< that answer, when it scores near the best
};

/// `source_axis` and `target_axis` in their clouds' frames (world mm). InputError for an empty
/// cloud, a non-unit axis direction or invalid params.
[[nodiscard]] AxisCoarseResult coarse_from_axes(const PointCloud& source,
                                                const SymmetryAxis& source_axis,
                                                const PointCloud& target,
                                                const SymmetryAxis& target_axis,
                                                const AxisCoarseParams& params = {});

}  // namespace inspect3d::reg
