#include "inspect3d/cloud/ransac.hpp"

#include "cloud/cloud_checks.hpp"
#include "cloud/ransac_shapes.hpp"
#include "inspect3d/core/format.hpp"

namespace inspect3d::cloud {
namespace {

PlaneModel to_world(const PlaneModel& m, const Eigen::Vector3d& shift) {
  return {m.normal, m.d - m.normal.dot(shift)};  // n . (x - shift) + d = 0
}
SphereModel to_world(const SphereModel& m, const Eigen::Vector3d& shift) {
  return {m.centre + shift, m.radius};
}
CylinderModel to_world(const CylinderModel& m, const Eigen::Vector3d& shift) {
  return {m.point + shift, m.axis, m.radius};
}

template <class Shape>
RansacResult<typename Shape::Model> fit(const detail::CentredPoints& pts, const RansacParams& p,
                                        const Shape& shape, const char* name,
                                        const std::vector<size_t>& pool = {}) {
  RansacResult<typename Shape::Model> r;
  const size_t candidates = pool.empty() ? pts.size() : pool.size();
  if (candidates < static_cast<size_t>(Shape::kSample)) {
    r.reason = std::string(name) + ": " + std::to_string(candidates) +
               (pool.empty() ? " usable points, " : " points in the support height range, ") +
               std::to_string(Shape::kSample) + " needed";
    return r;
  }
  const auto loop = detail::run_ransac(pts, p, shape, pool);
  r.iterations = loop.iterations;
  if (!loop.found) {
    r.reason = std::string(name) + ": no valid hypothesis in " + std::to_string(loop.iterations) +
               " samples (degenerate data or constraints)";
    return r;
  }
  r.found = true;
  r.model = to_world(loop.model, pts.shift);
  r.rms_mm = loop.rms;
  r.inliers.reserve(loop.inliers.size());
  for (const size_t i : loop.inliers) r.inliers.push_back(pts.ids[i]);  // ascending: ids are
  return r;
}

detail::CentredPoints prepare(const PointCloud& cloud, const RansacParams& p, const char* name) {
  detail::check_cloud(cloud, name);
  detail::check_ransac_params(p, name);
  return detail::centred_points(cloud, cloud.has_normals() && p.normal_threshold_rad > 0.0);
}

}  // namespace

RansacResult<PlaneModel> ransac_plane(const PointCloud& cloud, const RansacParams& params) {
  const auto pts = prepare(cloud, params, "ransac_plane");
  return fit(pts, params, detail::PlaneShape{detail::normal_cos(params, pts), {}}, "ransac_plane");
}

RansacResult<SphereModel> ransac_sphere(const PointCloud& cloud, const RansacParams& params) {
  const auto pts = prepare(cloud, params, "ransac_sphere");
  const detail::SphereShape shape{detail::normal_cos(params, pts), params.min_radius_mm,
                                  params.max_radius_mm};
  return fit(pts, params, shape, "ransac_sphere");
}

RansacResult<CylinderModel> ransac_cylinder(const PointCloud& cloud, const RansacParams& params) {
  if (!cloud.has_normals()) {
    throw InputError("ransac_cylinder: the cloud has no normals (run estimate_normals first)");
  }
  if (!(params.normal_threshold_rad > 0.0)) {
    throw InputError("ransac_cylinder: normal_threshold_rad must be > 0");
  }
  const auto pts = prepare(cloud, params, "ransac_cylinder");
  const detail::CylinderShape shape{detail::normal_cos(params, pts), params.min_radius_mm,
                                    params.max_radius_mm};
  return fit(pts, params, shape, "ransac_cylinder");
}

namespace {

void check_constraint(const HeightConstraint& hc) {
  if (!hc.up.allFinite() || !(hc.up.norm() > 0.0)) {
    throw InputError("hc_ransac: up is not a direction");
  }
  detail::check_param("hc_ransac", "max_tilt_rad", hc.max_tilt_rad, 0.0);
  detail::check_param("hc_ransac", "object_min_mm", hc.object_min_mm, -1e300);
  if (std::isnan(hc.support_min_mm) || std::isnan(hc.support_max_mm) ||
      std::isnan(hc.object_max_mm) || hc.support_min_mm > hc.support_max_mm) {
    throw InputError("hc_ransac: support_min_mm = " + format_number(hc.support_min_mm) +
                     ", support_max_mm = " + format_number(hc.support_max_mm) +
                     ", object_max_mm = " + format_number(hc.object_max_mm) + " invalid");
  }
}

// The height constraint acts twice: samples come only from points whose height lies in the
// support range (widened by the threshold), which raises the inlier ratio of the sample pool
// from the support's share of the scene to nearly 1; and a hypothesis must be tilted by at
// most max_tilt_rad from up and cross the vertical through the points' mean inside the range.
std::vector<size_t> support_pool(const detail::CentredPoints& pts, const Eigen::Vector3d& up,
                                 const HeightConstraint& hc, double margin) {
  std::vector<size_t> pool;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double h = up.dot(pts.shift) + up.dot(pts.p[i]);
    if (h >= hc.support_min_mm - margin && h <= hc.support_max_mm + margin) pool.push_back(i);
  }
  return pool;
}

// Support inliers, object (height above the support in (lo, object_max_mm]) and the rest.
void split_by_height(const detail::CentredPoints& pts, const HeightConstraint& hc, double lo,
                     HcRansacResult& r) {
  const PlaneModel& m = r.support.model;
  const double d_centred = m.d + m.normal.dot(pts.shift);  // the plane in the centred frame
  const auto& in = r.support.inliers;
  size_t next = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const std::uint32_t id = pts.ids[i];
    if (next < in.size() && in[next] == id) {
      ++next;
      continue;
    }
    const double h = m.normal.dot(pts.p[i]) + d_centred;
    (h > lo && h <= hc.object_max_mm ? r.object : r.removed).push_back(id);
  }
}

}  // namespace

HcRansacResult hc_ransac(const PointCloud& cloud, const RansacParams& params,
                         const HeightConstraint& hc) {
  const auto pts = prepare(cloud, params, "hc_ransac");
  check_constraint(hc);
  const Eigen::Vector3d up = hc.up.normalized();
  const double cos_tilt = std::cos(hc.max_tilt_rad), base_height = up.dot(pts.shift);
  // A centred plane n . p + d = 0 meets the line shift + s up at s = -d / (n . up): world
  // height base_height + s.
  const detail::PlaneShape shape{detail::normal_cos(params, pts), [&](const PlaneModel& m) {
                                   const double c = m.normal.dot(up);
                                   if (!(std::abs(c) >= cos_tilt)) return false;
                                   const double h = base_height - m.d / c;
                                   return h >= hc.support_min_mm && h <= hc.support_max_mm;
                                 }};
  HcRansacResult r;
  const bool bounded = std::isfinite(hc.support_min_mm) || std::isfinite(hc.support_max_mm);
  const std::vector<size_t> pool =
      bounded ? support_pool(pts, up, hc, params.threshold_mm) : std::vector<size_t>{};
  if (bounded && pool.size() < 3) {
    r.support.reason = "hc_ransac: " + std::to_string(pool.size()) +
                       " points in the support height range, 3 needed";
    return r;
  }
  r.support = fit(pts, params, shape, "hc_ransac", pool);
  if (!r.support.found) return r;
  PlaneModel& m = r.support.model;
  if (m.normal.dot(up) < 0.0) m = {-m.normal, -m.d};  // heights above the support are > 0
  split_by_height(pts, hc, hc.object_min_mm > 0.0 ? hc.object_min_mm : params.threshold_mm, r);
  return r;
}

}  // namespace inspect3d::cloud
