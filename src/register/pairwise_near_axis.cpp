#include <tbb/parallel_for.h>

#include <numbers>
#include <vector>

#include "icp_internal.hpp"
#include "inspect3d/cloud/transform.hpp"
#include "pairwise_internal.hpp"

namespace inspect3d::reg::detail {
namespace {

Eigen::Isometry3d turned(const SymmetryAxis& axis, double angle, const Eigen::Isometry3d& pose) {
  return Eigen::Translation3d(axis.point) * Eigen::AngleAxisd(angle, axis.direction) *
         Eigen::Translation3d(-axis.point) * pose;
}

// Every k-th usable source point, at most ~5000: enough to see a feature of 1 % of the view.
std::vector<Eigen::Vector3d> score_points(const PointCloud& source) {
  std::vector<Eigen::Vector3d> all;
  for (size_t i = 0; i < source.size(); ++i)
    if (source.is_valid(i) && source.positions[i].allFinite())
      all.push_back(source.positions[i].cast<double>());
  const size_t step = std::max<size_t>(1, all.size() / 5000);
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < all.size(); i += step) out.push_back(all[i]);
  return out;
}

// Fraction of the points on the target's surface under `pose`: nearest target sample within
// 1 mm and point-to-plane distance to it within `tolerance_mm`. ICP's fitness counts
// point-to-point distances, which on a reference sampled at 0.25 mm are mostly sampling
// spacing; the plane distance is the scan's noise, so a 1 % feature that does not fit shows.
double surface_score(const std::vector<Eigen::Vector3d>& points, const IcpTarget& target,
                     const Eigen::Isometry3d& pose, double tolerance_mm) {
  const IcpTarget::Data& t = target.data();
  size_t on = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3f q = (pose * p - t.centre).cast<float>();
    cloud::Neighbor nb;
    if (!t.tree->nearest(q, nb) || nb.dist_sq > 1.0f) continue;
    const Eigen::Vector3f& n = t.normals[nb.index];
    if (n.allFinite() && std::abs(n.dot(q - t.points[nb.index])) <= tolerance_mm) ++on;
  }
  return points.empty() ? 0.0 : static_cast<double>(on) / static_cast<double>(points.size());
}

}  // namespace

NearAxisOutcome best_about_near_axis(const PointCloud& source, const IcpTarget& target,
                                     const RegistrationResult& fine,
                                     const std::optional<Eigen::Isometry3d>& twin,
                                     const PairwiseParams& p) {
  const SymmetryGroup& sym = p.geometry.target_symmetry;
  std::vector<Eigen::Isometry3d> starts;
  for (int k = 1; k < p.near_axis_starts; ++k)
    starts.push_back(turned(*sym.near_revolution_axis,
                            2.0 * std::numbers::pi * k / p.near_axis_starts,
                            fine.target_from_source));
  if (twin) starts.push_back(*twin);
  // Each run is deterministic and lands in its own slot: the outcome does not depend on timing.
  std::vector<RegistrationResult> runs(starts.size());
  tbb::parallel_for(size_t{0}, starts.size(),
                    [&](size_t i) { runs[i] = icp(source, target, starts[i], p.icp); });
  runs.push_back(fine);
  const std::vector<Eigen::Vector3d> points = score_points(source);
  const double tol =
      p.icp.max_distance_schedule_mm.empty() ? 0.15 : p.icp.max_distance_schedule_mm.back();
  std::vector<double> score(runs.size(), -1.0);
  tbb::parallel_for(size_t{0}, runs.size(), [&](size_t i) {
    if (runs[i].trustworthy())
      score[i] = surface_score(points, target, runs[i].target_from_source, tol);
  });
  size_t best = runs.size() - 1;  // the fine pose unless another fits better
  for (size_t i = 0; i < runs.size(); ++i)
    if (score[i] > score[best]) best = i;
  NearAxisOutcome out;
  out.starts = static_cast<int>(starts.size());
  out.best = runs[best];
  out.best_score = score[best];
  // Fine poses: the same pose (or an exact twin) to ~0.01 rad / 0.05 mm at the source centroid.
  const Eigen::Vector3d c = cloud::centroid(source);
  for (size_t i = 0; i < runs.size(); ++i)
    if (score[i] >= 0 &&
        !sym.equivalent(out.best.target_from_source, runs[i].target_from_source, c, 0.01, 0.05))
      out.runner_up_score = std::max(out.runner_up_score, score[i]);
  return out;
}

}  // namespace inspect3d::reg::detail
