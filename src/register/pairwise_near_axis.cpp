#include <tbb/parallel_for.h>

#include <algorithm>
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

// `pose` turned upside down: half a turn about a line across the axis through the target's
// centre along it. A flat part seen from one side can fit, flipped, its other side's rim and
// faces; turns about the axis alone never reach the right pose from there.
Eigen::Isometry3d flipped(const SymmetryAxis& axis, const Eigen::Vector3d& target_centre,
                          const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d a = axis.direction.normalized();
  const SymmetryAxis across{axis.point + a * a.dot(target_centre - axis.point), a.unitOrthogonal()};
  return turned(across, std::numbers::pi, pose);
}

// The fine pose turned about the axis in `steps` equal steps (without the fine pose itself), and,
// with `flips`, the same turns of it flipped upside down (every half turn about a line across
// the axis is one of those).
std::vector<Eigen::Isometry3d> axis_starts(const SymmetryAxis& axis,
                                           const Eigen::Vector3d& target_centre,
                                           const Eigen::Isometry3d& fine, int steps, bool flips) {
  std::vector<Eigen::Isometry3d> starts;
  const Eigen::Isometry3d upside_down = flipped(axis, target_centre, fine);
  for (int k = 0; k < steps; ++k) {
    const double angle = 2.0 * std::numbers::pi * k / steps;
    if (k > 0) starts.push_back(turned(axis, angle, fine));
    if (flips) starts.push_back(turned(axis, angle, upside_down));
  }
  return starts;
}

// Every k-th usable source point, at most ~5000: enough to see a feature of 1 % of the view.
std::vector<Eigen::Vector3d> score_points(const PointCloud& source) {
  std::vector<Eigen::Vector3d> all;
  for (size_t i = 0; i < source.size(); ++i)
    if (source.is_valid(i) && source.positions[i].allFinite())
      all.push_back(source.origin + source.positions[i].cast<double>());
  const size_t step = std::max<size_t>(1, all.size() / 5000);
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < all.size(); i += step) out.push_back(all[i]);
  return out;
}

struct SurfaceFit {
  double on = 0;        ///< fraction of the points on the target's surface
  double misfit = 0;    ///< fraction near the target (within 3 mm) but off its surface
  double conflict = 0;  ///< fraction near the target but > 4x the tolerance off its tangent plane
};

// Points on the target's surface under `pose`: nearest target sample within 1 mm and
// point-to-plane distance to it within `tolerance_mm`. ICP's fitness counts point-to-point
// distances, which on a reference sampled at 0.25 mm are mostly sampling spacing; the plane
// distance is the scan's noise, so a 1 % feature that does not fit shows. Misfit counts only
// points near the target: between two views, the part of the source the target never saw is
// not a misfit of the pose.
SurfaceFit surface_fit(const std::vector<Eigen::Vector3d>& points, const IcpTarget& target,
                       const Eigen::Isometry3d& pose, double tolerance_mm) {
  const IcpTarget::Data& t = target.data();
  size_t on = 0, near = 0, conflict = 0;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3f q = (pose * p - t.centre).cast<float>();
    cloud::Neighbor nb;
    if (!t.tree->nearest(q, nb) || nb.dist_sq > 9.0f) continue;
    ++near;
    const Eigen::Vector3f& n = t.normals[nb.index];
    if (!n.allFinite()) continue;
    const float plane = std::abs(n.dot(q - t.points[nb.index]));
    on += nb.dist_sq <= 1.0f && plane <= tolerance_mm;
    conflict += plane > 4.0 * tolerance_mm;
  }
  if (points.empty()) return {};
  const double count = static_cast<double>(points.size());
  return {static_cast<double>(on) / count, static_cast<double>(near - on) / count,
          static_cast<double>(conflict) / count};
}

// Poses from every start, cheaply: a few thousand source points and a short schedule find the
// basin each start falls into, which is all the ranking needs.
std::vector<RegistrationResult> quick_runs(const PointCloud& source, const IcpTarget& target,
                                           const std::vector<Eigen::Isometry3d>& starts,
                                           const IcpParams& full) {
  IcpParams quick = full;
  quick.max_source_points =
      std::min<size_t>(full.max_source_points ? full.max_source_points : 3000, 3000);
  quick.max_iterations = std::min(full.max_iterations, 30);
  std::vector<RegistrationResult> runs(starts.size());
  // Each run is deterministic and lands in its own slot: the outcome does not depend on timing.
  tbb::parallel_for(size_t{0}, starts.size(),
                    [&](size_t i) { runs[i] = icp(source, target, starts[i], quick); });
  return runs;
}

// Quick runs are ranked whatever their status (a short run may stop before it converges); the
// refined ones only when trustworthy.
std::vector<SurfaceFit> fits(const std::vector<RegistrationResult>& runs,
                             const std::vector<Eigen::Vector3d>& points, const IcpTarget& target,
                             double tol, bool trusted_only) {
  std::vector<SurfaceFit> fit(runs.size(), SurfaceFit{-1.0, 0.0});
  tbb::parallel_for(size_t{0}, runs.size(), [&](size_t i) {
    const bool usable =
        trusted_only ? runs[i].trustworthy() : runs[i].status != RegistrationStatus::Failed;
    if (usable) fit[i] = surface_fit(points, target, runs[i].target_from_source, tol);
  });
  return fit;
}

// The quick runs' best few distinct poses (and any within 0.05 of the best), refined with the
// full ICP: the ranking that decides trust is made between fully refined poses only. Starts that
// fell into the same basin count once, so that the best few are different answers: otherwise the
// four best can all be one wrong turn and the right pose is never refined to compete with it.
std::vector<size_t> to_refine(const std::vector<SurfaceFit>& quick,
                              const std::vector<RegistrationResult>& runs, const SymmetryGroup& sym,
                              const Eigen::Vector3d& centre, size_t keep) {
  std::vector<size_t> order(quick.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return quick[a].on > quick[b].on; });
  std::vector<size_t> out;
  for (size_t i : order) {
    if (quick[i].on < 0) break;
    if (out.size() >= keep && quick[i].on < quick[order[0]].on - 0.05) break;
    // Quick runs stop early: the same basin to ~1 deg / 0.2 mm.
    const bool seen = std::any_of(out.begin(), out.end(), [&](size_t j) {
      return sym.equivalent(runs[i].target_from_source, runs[j].target_from_source, centre, 0.02,
                            0.2);
    });
    if (!seen) out.push_back(i);
  }
  return out;
}

}  // namespace

NearAxisOutcome best_about_near_axis(const PointCloud& source, const IcpTarget& target,
                                     const RegistrationResult& fine,
                                     const std::optional<Eigen::Isometry3d>& twin,
                                     const PairwiseParams& p) {
  const SymmetryGroup& sym = p.geometry.target_symmetry;
  std::vector<Eigen::Isometry3d> starts =
      axis_starts(*sym.near_revolution_axis, target.data().centre, fine.target_from_source,
                  p.near_axis_starts, p.near_axis_flips);
  if (twin) starts.push_back(*twin);
  const std::vector<Eigen::Vector3d> points = score_points(source);
  const double tol =
      p.icp.max_distance_schedule_mm.empty() ? 0.15 : p.icp.max_distance_schedule_mm.back();
  const std::vector<RegistrationResult> quick = quick_runs(source, target, starts, p.icp);
  const Eigen::Vector3d c = cloud::centroid(source);
  const std::vector<size_t> refine =
      to_refine(fits(quick, points, target, tol, false), quick, sym, c, 4);
  std::vector<RegistrationResult> runs(refine.size());
  tbb::parallel_for(size_t{0}, refine.size(), [&](size_t i) {
    runs[i] = icp(source, target, quick[refine[i]].target_from_source, p.icp);
  });
  runs.push_back(fine);
  const std::vector<SurfaceFit> fit = fits(runs, points, target, tol, true);
  size_t best = runs.size() - 1;  // the fine pose unless another fits better
  for (size_t i = 0; i < runs.size(); ++i)
    if (fit[i].on > fit[best].on) best = i;
  NearAxisOutcome out;
  out.starts = static_cast<int>(starts.size());
  out.best = runs[best];
  out.best_score = fit[best].on;
  out.best_misfit = fit[best].misfit;
  out.best_conflict = fit[best].conflict;
  // Fine poses: the same pose (or an exact twin) to ~0.01 rad / 0.05 mm at the source centroid.
  for (size_t i = 0; i < runs.size(); ++i)
    if (fit[i].on >= 0 &&
        !sym.equivalent(out.best.target_from_source, runs[i].target_from_source, c, 0.01, 0.05))
      out.others.push_back({fit[i].on, fit[i].conflict});
  return out;
}

}  // namespace inspect3d::reg::detail
