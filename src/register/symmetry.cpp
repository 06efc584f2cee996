#include "inspect3d/register/symmetry.hpp"

namespace inspect3d::reg {
namespace {

// The rotation about `axis` closest to the motion e (the "twist" of e's rotation about the axis
// direction, through the axis point): what a solid of revolution cannot tell from e.
Eigen::Isometry3d twist_about(const SymmetryAxis& axis, const Eigen::Isometry3d& e) {
  const Eigen::Quaterniond q(e.linear());
  const Eigen::Vector3d u = axis.direction.normalized();
  Eigen::Quaterniond twist(q.w(), 0, 0, 0);
  twist.vec() = q.vec().dot(u) * u;
  if (twist.norm() < 1e-12) return Eigen::Isometry3d::Identity();  // a half-turn across the axis
  twist.normalize();
  return Eigen::Translation3d(axis.point) * twist * Eigen::Translation3d(-axis.point);
}

bool near_identity(const Eigen::Isometry3d& e, const Eigen::Vector3d& x, double max_rad,
                   double max_mm) {
  return Eigen::AngleAxisd(e.linear()).angle() <= max_rad && (e * x - x).norm() <= max_mm;
}

// s * pose, turned about the continuous axis (if any) as close to `other` as it allows.
Eigen::Isometry3d twin(const SymmetryGroup& g, const Eigen::Isometry3d& s,
                       const Eigen::Isometry3d& pose, const Eigen::Isometry3d& other) {
  const Eigen::Isometry3d t = s * pose;
  if (!g.continuous_axis) return t;
  return twist_about(*g.continuous_axis, other * t.inverse()) * t;
}

}  // namespace

Eigen::Isometry3d SymmetryGroup::nearest_twin(const Eigen::Isometry3d& pose,
                                              const Eigen::Isometry3d& other) const {
  const auto angle = [&](const Eigen::Isometry3d& t) {
    return Eigen::AngleAxisd(t.linear() * other.linear().transpose()).angle();
  };
  Eigen::Isometry3d best = twin(*this, Eigen::Isometry3d::Identity(), pose, other);
  double best_rad = angle(best);
  for (const Eigen::Isometry3d& s : motions) {
    const Eigen::Isometry3d t = twin(*this, s, pose, other);
    if (angle(t) < best_rad) best = t, best_rad = angle(t);
  }
  return best;
}

bool SymmetryGroup::equivalent(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b,
                               const Eigen::Vector3d& source_point, double max_rad,
                               double max_mm) const {
  const Eigen::Isometry3d d = b * a.inverse();  // b = d * a: the motion between the poses
  const Eigen::Vector3d x = a * source_point;   // where it matters, target frame
  auto close = [&](const Eigen::Isometry3d& s) {
    Eigen::Isometry3d e = s.inverse() * d;  // what is left after the symmetry s
    if (continuous_axis) e = twist_about(*continuous_axis, e).inverse() * e;
    return near_identity(e, x, max_rad, max_mm);
  };
  if (close(Eigen::Isometry3d::Identity())) return true;
  for (const Eigen::Isometry3d& s : motions)
    if (close(s)) return true;
  return false;
}

}  // namespace inspect3d::reg
