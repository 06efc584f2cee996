#pragma once
// The rigid motions that map a part onto itself, and when two poses are the same up to them.
//
// A symmetric part (a cover with four evenly spaced bolt holes, a flange, a shaft) has more than
// one pose that fits a view of it equally well: the "twins" that registration reports as
// Ambiguous. When the reference itself is symmetric, those twins are not a doubt about the part
// but the same answer: every twin gives the same deviation from the reference at every point,
// because the reference looks the same from all of them. Registration then only needs to know
// the pose modulo the symmetry (inspect::find_reference_symmetry finds it on a CAD mesh).
//
// The motions are in the target (reference) frame: S maps the reference onto itself, so for a
// pose a = target_from_source, S * a is a twin of a.
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

namespace inspect3d::reg {

struct SymmetryAxis {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();       ///< a point on the axis, mm
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit
};

struct SymmetryGroup {
  /// The discrete symmetries other than the identity (e.g. 3 rotations for a 4-fold part).
  std::vector<Eigen::Isometry3d> motions;
  /// A solid of revolution: every rotation about this axis is a symmetry too.
  std::optional<SymmetryAxis> continuous_axis;
  /// A solid of revolution but for small features (bolt holes, a notch): poses turned about this
  /// axis differ only where those features are, so geometric registration tries them all
  /// (PairwiseParams::near_axis_starts) before it trusts one.
  std::optional<SymmetryAxis> near_revolution_axis;
  /// What was found, for a report ("4-fold about (0, 0, 1) through (0, 0, 1.5) mm", "none").
  std::string description = "none";

  [[nodiscard]] bool empty() const { return motions.empty() && !continuous_axis; }

  /// Whether pose `b` is a twin of pose `a` (or equal to it): b = S * a for a symmetry S (or the
  /// identity), to within `max_rad` of rotation and `max_mm` of displacement of `source_point`
  /// (source frame: e.g. the source centroid, where a view's pose error matters).
  [[nodiscard]] bool equivalent(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                                const Eigen::Vector3d& source_point, double max_rad,
                                double max_mm) const;

  /// The twin S * pose (S a symmetry or the identity) whose rotation is nearest to `other`'s:
  /// e.g. an estimate made comparable with a known true pose. Twins differ by whole symmetry
  /// rotations, so the rotation tells them apart even where the translation cannot (a view
  /// centred on the axis).
  [[nodiscard]] Eigen::Isometry3d nearest_twin(const Eigen::Isometry3d& pose,
                                               const Eigen::Isometry3d& other) const;
};

}  // namespace inspect3d::reg
